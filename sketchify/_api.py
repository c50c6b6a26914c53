"""Public API: photo -> sketch."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._io import load_image, resize_max_side
from ._styles import get_style

__all__ = ["Sketch", "sketch"]


class Sketch(NamedTuple):
    """Result of :func:`sketch`.

    Attributes:
        ink: float32 (H, W) ink map in [0, 1] (1 = full ink).
        rendered: float32 (H, W) rendered sketch ``1 - ink`` (what a person sees; 1 = paper).
        style: the style's name.
        params: the parameters used (defaults with the overrides applied).
    """

    ink: np.ndarray
    rendered: np.ndarray
    style: str
    params: dict


def sketch(image, *, style: str = "ink", max_side: int | None = None, **overrides) -> Sketch:
    """Turn a photo into a sketch.

    Args:
        image: a path, or a float32 array (H, W) or (H, W, 3) in [0, 1].
        style: a preset name (see :data:`sketchify.STYLES` or ``sketchify styles``).
        max_side: downscale so that the longer side is at most this many pixels.
        **overrides: any parameter of the style (e.g. ``sigma_c=1.5`` for ``ink``).

    Returns:
        :class:`Sketch` ``(ink, rendered, style, params)``; unpack as
        ``ink, rendered, *_ = sketch(...)``.

    Example:
        >>> from skimage import data
        >>> import sketchify
        >>> photo = data.astronaut()[::4, ::4] / 255.0
        >>> ink, rendered, name, params = sketchify.sketch(photo, style="ink")
        >>> ink.shape, rendered.dtype
        ((128, 128), dtype('float32'))
    """
    st = get_style(style)
    unknown = sorted(set(overrides) - set(st.params))
    if unknown:
        raise ValueError(
            f"unknown parameter(s) {', '.join(map(repr, unknown))} for style {style!r}; "
            f"valid: {', '.join(sorted(st.params))}"
        )
    if isinstance(image, (str, Path)):
        image = load_image(image)
    elif not isinstance(image, np.ndarray):
        raise TypeError(f"image must be a path or a numpy array, got {type(image).__name__}")
    elif not np.issubdtype(image.dtype, np.floating):
        raise TypeError(f"image array must be float in [0, 1], got dtype {image.dtype}; "
                        "use sketchify.load_image() for files")
    if image.ndim == 3 and image.shape[2] == 4:
        image = image[..., :3] * image[..., 3:] + (1.0 - image[..., 3:])
    image = image.astype(np.float32, copy=False)
    if max_side is not None:
        image = resize_max_side(image, max_side)
    params = {**st.params, **overrides}
    ink = np.clip(st.render(image, **params), 0.0, 1.0).astype(np.float32)
    return Sketch(ink, (1.0 - ink).astype(np.float32), st.name, params)
