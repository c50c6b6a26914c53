"""Line drawing -> strokes, in one call."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._fit import FitParams, fit_paths
from ._refine import RefineParams, refine
from ._strokes import StrokeSet
from ._trace import trace_paths

__all__ = ["vectorize_ink", "DETAIL_LEVELS", "DetailLevel", "detail_params"]


@dataclass(frozen=True)
class DetailLevel:
    """How much of a drawing a vectorization keeps.

    Attributes:
        tolerance: fit tolerance (px), :attr:`FitParams.tolerance`.
        lam_count: cost of one more segment, :attr:`FitParams.lam_count`.
        min_length: traced paths shorter than this (px) are dropped.
    """

    tolerance: float
    lam_count: float
    min_length: float


#: detail level name -> :class:`DetailLevel`
DETAIL_LEVELS = {"low": DetailLevel(tolerance=2.0, lam_count=20.0, min_length=16.0),
                 "medium": DetailLevel(tolerance=1.2, lam_count=6.0, min_length=8.0),
                 "high": DetailLevel(tolerance=0.7, lam_count=2.0, min_length=4.0)}


def detail_params(detail: str = "medium", **overrides) -> FitParams:
    """The :class:`FitParams` of a detail level, with any non-None field in ``overrides``."""
    if detail not in DETAIL_LEVELS:
        raise ValueError(f"detail must be one of {', '.join(map(repr, DETAIL_LEVELS))}, got {detail!r}")
    level = DETAIL_LEVELS[detail]
    fields = {"tolerance": level.tolerance, "lam_count": level.lam_count}
    fields.update({k: v for k, v in overrides.items() if v is not None})
    return FitParams(**fields)


def vectorize_ink(ink: np.ndarray, *, detail: str = "medium", min_length: float | None = None,
                  threshold="otsu", fit: FitParams | None = None, refine_steps: int = 0,
                  refine_params: RefineParams | None = None, device=None) -> StrokeSet:
    """Turn an ink map into open quadratic-Bézier strokes.

    Trace centerlines (:func:`vectorize.trace_paths`), fit them with chains of quadratic
    Béziers (:func:`vectorize.fit_paths`), and optionally refine the strokes against the ink
    map through the soft rasterizer (``refine_steps > 0``).

    Args:
        ink: float32 (H, W) in [0, 1], 1 = ink.
        detail: ``"low"``, ``"medium"`` or ``"high"``: fit tolerance, segment cost and
            minimum stroke length together; ``fit`` and ``min_length`` override them.
        min_length: drop traced paths shorter than this (px).
        threshold: binarization threshold (``"otsu"`` or a number in (0, 1)).
        refine_steps: Adam steps of gradient refinement (0 = none).

    Returns:
        :class:`StrokeSet` in pixel coordinates (one ``group`` per chain).
    """
    default_fit = detail_params(detail)  # also validates `detail`
    a = np.asarray(ink)
    if a.ndim != 2:
        raise ValueError(f"ink must have shape (H, W), got {a.shape}")
    if not np.issubdtype(a.dtype, np.floating) or not np.all(np.isfinite(a)):
        raise ValueError("ink must be a finite float array in [0, 1]")
    fit = fit or default_fit
    min_length = DETAIL_LEVELS[detail].min_length if min_length is None else min_length
    paths = trace_paths(a.astype(np.float32), threshold=threshold, min_length=min_length)
    strokes = fit_paths(paths, fit)
    if refine_steps and len(strokes):
        rp = refine_params or RefineParams(steps=int(refine_steps))
        strokes = refine(strokes, a, rp, device=device)
    strokes.meta.update(height=a.shape[0], width=a.shape[1])
    return strokes
