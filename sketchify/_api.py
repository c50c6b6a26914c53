"""Public API: photo -> sketch."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sketchcore.photo import check_image_array, check_stage_memory, prepare_image
from ._styles import get_style

__all__ = ["Sketch", "sketch", "check_image_arg", "check_style_memory"]


#: the memory check of a style (or ``"trace"``) at a working size: :func:`sketchcore.check_stage_memory`
check_style_memory = check_stage_memory
#: the checks of an image array: :func:`sketchcore.check_image_array`
check_image_arg = check_image_array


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


def sketch(image, *, style: str | None = None, max_side: int | None = None, **overrides) -> Sketch:
    """Turn a photo into a sketch.

    Args:
        image: a path, or a float32 array (H, W) or (H, W, 3) in [0, 1].
        style: a preset name (see :data:`sketchify.STYLES` or ``sketchify styles``); None:
            :func:`sketchify.default_style` (``learned`` where its network runs, else ``ink``).
        max_side: downscale so that the longer side is at most this many pixels (an integer
            in [1, 65536]).
        **overrides: any parameter of the style (e.g. ``sigma_c=1.5`` for ``ink``); each is
            checked against its documented range (:meth:`Style.describe_params`, ``sketchify
            styles --params``) before any work: unknown names, wrong types or values out of
            range raise a ValueError naming the parameter.

    Raises:
        TypeError: ``image`` is not a path or float array.
        ValueError: a bad style, parameter, or ``image`` (shape, NaN/inf, values outside [0, 1]).
        MemoryLimitError: (a ValueError and a MemoryError) the style's estimated memory at the
            working size (after ``max_side``) is more than the machine can give; checked from
            a file's header before it is decoded, and again before the style runs.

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
    if style is None:
        from ._styles import default_style

        style = default_style()
    if not isinstance(style, str):
        raise ValueError(f"style must be a style name (str), got {style!r}")
    st = get_style(style)
    params = st.check(overrides)  # every parameter, before any work on the image
    # the decode and the style's memory checked from a file's header, again at the working size
    image, _ = prepare_image(image, max_side=max_side, stage=st.name)
    ink = np.clip(st.render(image, **params), 0.0, 1.0).astype(np.float32)
    return Sketch(ink, (1.0 - ink).astype(np.float32), st.name, params)
