"""One image preparation for every entry point: a path or an array in, the working photo out.

:func:`prepare_image` is what :func:`sketchify.sketch`, :func:`sketchify.vectorize`,
:func:`sketchify.paint`, the batch, the web server and the networks' wrappers all call, so a
photo is loaded, validated, composited and resized the same way wherever it comes in:

1. a path is read by :func:`sketchcore.io.load_image` (EXIF orientation, palette, 16-bit, CMYK;
   transparency composited on white paper; the decode's and the ``stage``'s memory checked from
   the header; shrunk to ``max_side`` while decoding);
2. an array must be float, finite, in [0, 1], (H, W), (H, W, 1), (H, W, 3) or (H, W, 4); RGBA is
   composited on white paper, like a file;
3. ``mode="rgb"`` repeats a gray array to three channels (a file is always read as RGB, and the
   styles take a gray array as it is: ``mode="keep"``); ``mode="gray"`` gives (H, W) luma
   (Rec. 601, as for a file);
4. the longer side is brought down to ``max_side`` (:func:`sketchcore.io.resize_max_side`);
5. the ``stage``'s memory at the working size is checked (:mod:`sketchcore.memory`).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from .checks import check_image, check_int

__all__ = ["Prepared", "prepare_image", "check_image_array", "composite_on_white"]


class Prepared(NamedTuple):
    """The working photo: ``image`` float32 (H, W) or (H, W, 3) in [0, 1], C-contiguous, and
    the ``path`` it was read from (None for an array)."""

    image: np.ndarray
    path: Path | str | None


def check_image_array(image, *, name: str = "image", rgb: bool = False) -> np.ndarray:
    """Validate an image given as an array and return it as float32.

    Accepts a float array (H, W), (H, W, 1), (H, W, 3) or (H, W, 4) (RGBA) with finite values
    in [0, 1] (``rgb=True``: gray is repeated to RGB; RGBA keeps its alpha channel, see
    :func:`composite_on_white`). A wrong type or dtype is a TypeError, a wrong shape, NaN,
    infinity or a value outside [0, 1] a ValueError; each message names ``name``.
    """
    if not isinstance(image, np.ndarray):
        raise TypeError(f"{name} must be a path or a numpy array, got {type(image).__name__}")
    if not np.issubdtype(image.dtype, np.floating):
        raise TypeError(f"{name} array must be float in [0, 1], got dtype {image.dtype}; "
                        "use sketchify.load_image() for files")
    image = check_image(image, name=name, channels=(1, 3, 4))
    if rgb and image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=2)
    return image


def composite_on_white(image: np.ndarray) -> np.ndarray:
    """An RGBA (H, W, 4) image over white paper, ``rgb * a + (1 - a)``; anything else as it is."""
    if image.ndim == 3 and image.shape[2] == 4:
        return image[..., :3] * image[..., 3:] + (1.0 - image[..., 3:])
    return image


def prepare_image(image, *, max_side: int | None = None, stage: str | None = None, mode: str = "keep",
                  name: str = "image", **load_options) -> Prepared:
    """The working photo of a path or an array (the steps are in the module docstring).

    Args:
        image: a path (str or :class:`pathlib.Path`) or a float array in [0, 1].
        max_side: the longest side of the working photo, an integer in [1, 65536], or None.
        stage: a :data:`sketchcore.memory.MEMORY_MODEL` stage (a style name, ``"trace"``)
            whose memory at the working size is checked before any work; None: no check.
        mode: ``"keep"`` (a file as RGB, an array with its own channels), ``"rgb"`` (always
            (H, W, 3)) or ``"gray"`` (always (H, W)).
        name: how the messages name the argument.
        **load_options: more options of :func:`sketchcore.io.load_image` for a path
            (``max_pixels``, ``limit_hint``, ``memory_hint``).

    Raises:
        TypeError, ValueError: a bad array or ``max_side``; the errors of
        :func:`sketchcore.io.load_image` for a path; MemoryLimitError: the ``stage`` cannot fit.
    """
    from .checks import as_gray, check_in
    from .io import load_image, resize_max_side

    mode = check_in(mode, "mode", ("keep", "rgb", "gray"))
    if max_side is not None:
        max_side = check_int(max_side, "max_side", 1, 65536)
    path = image if isinstance(image, (str, Path)) else None
    if path is not None:
        img = load_image(path, mode="gray" if mode == "gray" else "rgb", max_side=max_side, stage=stage,
                         **load_options)
    else:
        img = composite_on_white(check_image_array(image, name=name, rgb=mode == "rgb"))
        if mode == "gray" and img.ndim == 3:
            img = as_gray(img) if img.shape[2] == 3 else img[..., 0]
    img = img.astype(np.float32, copy=False)
    if max_side is not None:
        img = resize_max_side(img, max_side)
    if stage is not None:
        check_stage_memory(stage, img, path=path)
    return Prepared(np.ascontiguousarray(img), path)


def check_stage_memory(stage: str, image: np.ndarray, *, path=None) -> int:
    """Refuse, before the work, a ``stage`` (a style name or ``"trace"``) on ``image``
    (H, W[, C]) whose estimated memory (:data:`sketchcore.memory.MEMORY_MODEL`) is more than
    the machine can give; returns the estimate (bytes).

    Raises:
        MemoryLimitError: the message names ``path`` (or says "not enough memory"), the
            estimate, the available memory and ``--max-side`` / ``max_side=``.
    """
    from .memory import check_stage

    h, w = image.shape[:2]
    what = f"style {stage!r} at {w}x{h}" if stage != "trace" else f"tracing {w}x{h}"
    return check_stage(stage, h * w, what=what, path=path)
