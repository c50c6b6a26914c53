"""Public vector API: photo or line drawing -> strokes -> SVG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._api import sketch
from sketchcore.io import load_image, resize_max_side

__all__ = ["vectorize", "trace", "save_svg"]


def _fit_params(tolerance, lam_len, lam_curv, lam_count, detail):
    from vectorize import detail_params

    return detail_params(detail, tolerance=tolerance, lam_len=lam_len, lam_curv=lam_curv,
                         lam_count=lam_count)


def trace(drawing, *, detail: str = "medium", min_length: float | None = None,
          threshold="otsu", tolerance: float | None = None, lam_len: float | None = None,
          lam_curv: float | None = None, lam_count: float | None = None,
          refine_steps: int = 0, max_side: int | None = None):
    """Vectorize an existing line drawing (dark lines on light paper: a scan, a sketch).

    Args:
        drawing: a path or a float array (H, W) / (H, W, 3) in [0, 1] (paper = 1).
        detail, min_length, threshold, refine_steps: see :func:`vectorize.vectorize_ink`.
        tolerance, lam_len, lam_curv, lam_count: fitting weights (:class:`vectorize.FitParams`).

    Returns:
        (strokes, ink): the :class:`vectorize.StrokeSet` and the ink map it came from.
    """
    from vectorize import vectorize_ink

    if isinstance(drawing, (str, Path)):
        img = load_image(drawing, mode="gray")
    else:
        from sketchcore.checks import as_gray

        from ._api import check_image_arg

        img = check_image_arg(drawing, name="drawing")
        if img.ndim == 3:
            img = as_gray(img[..., :3]) if img.shape[2] >= 3 else img[..., 0]
    if max_side is not None:
        img = resize_max_side(img, max_side)
    ink = np.clip(1.0 - img, 0, 1).astype(np.float32)
    fit = _fit_params(tolerance, lam_len, lam_curv, lam_count, detail)
    strokes = vectorize_ink(ink, detail=detail, min_length=min_length, threshold=threshold, fit=fit,
                            refine_steps=refine_steps)
    return strokes, ink


def vectorize(image, *, style: str = "ink", detail: str = "medium", min_length: float | None = None,
              tolerance: float | None = None, lam_len: float | None = None,
              lam_curv: float | None = None, lam_count: float | None = None,
              refine_steps: int | None = None, max_side: int | None = None, **overrides):
    """Photo -> line drawing (``style``) -> strokes.

    ``refine_steps=None`` takes the style's default (:data:`sketchify.DEFAULT_REFINE_STEPS`:
    the ``learned`` style refines its strokes against the network's outline through the soft
    rasterizer; the classical styles do not).

    Returns:
        (strokes, ink): the :class:`vectorize.StrokeSet` in pixels and the ink map.

    Example:
        >>> from skimage import data
        >>> import sketchify
        >>> strokes, ink = sketchify.vectorize(data.astronaut()[::4, ::4] / 255.0)
        >>> len(strokes) > 10
        True
    """
    from vectorize import vectorize_ink

    from ._styles import DEFAULT_REFINE_STEPS

    res = sketch(image, style=style, max_side=max_side, **overrides)
    if refine_steps is None:
        refine_steps = DEFAULT_REFINE_STEPS.get(style, 0)
    fit = _fit_params(tolerance, lam_len, lam_curv, lam_count, detail)
    strokes = vectorize_ink(res.ink, detail=detail, min_length=min_length, fit=fit,
                            refine_steps=refine_steps)
    return strokes, res.ink


def save_svg(path, strokes, width: int, height: int, *, protect=(), **kw) -> dict:
    """Write strokes as SVG (atomically, through :func:`sketchcore.atomic_write`); refuses to
    overwrite a protected input; a failed write raises :class:`sketchcore.ImageWriteError`."""
    from vectorize import write_svg

    return write_svg(Path(path), strokes, int(width), int(height), protect=protect, **kw)
