"""Edge-map methods for the boundary benchmark: one calling convention for all.

A method maps a float32 RGB image in [0, 1] to a float32 (H, W) edge strength in [0, 1]
(brighter = more likely a boundary), as the BSDS500 benchmark expects. Soft strengths
(not binary maps) are what ODS/OIS/AP are meant for: the benchmark sweeps a threshold.

The DoG-based line drawings (``xdog``, ``fdog``) draw their line on the *dark side* of a
step edge, ``d`` pixels away from it (``d`` ~ 1.2 sigma + the pre-smoothing; see
:func:`dog_line_offset`). For boundary scoring their strength is read ``d`` pixels towards
the dark side (``mode="boundary"``, the default), which puts the line on the boundary; on 8
BSDS train images this alone lifted FDoG's ODS from 0.52 to 0.61 (``mode="response"`` keeps
the raw, displaced line for comparison). The scales were chosen on the BSDS *train* split
with ``benchmarks/tune_bsds.py``.
"""

from __future__ import annotations

from typing import Callable

import cv2
import numpy as np

import filters
import sketchcore.checks
from sketchcore.checks import as_gray
from filters._gauss import gaussian

__all__ = ["EDGE_METHODS", "edge_method", "dog_line_offset"]


def _normalize(x: np.ndarray, q: float = 0.999) -> np.ndarray:
    m = float(np.quantile(x, q)) if x.size else 0.0
    return np.clip(x / m, 0, 1).astype(np.float32) if m > 0 else np.zeros_like(x, np.float32)


def dog_line_offset(pre_sigma: float, sigma_c: float, rho: float, k: float = 1.6) -> float:
    """Distance (px) from a step edge to the minimum of its DoG response (the drawn line)."""
    x = np.arange(-40, 40.001, 0.05)
    step = (x >= 0).astype(np.float64)

    def g(s):
        kern = np.exp(-0.5 * (x / s) ** 2)
        return kern / kern.sum()

    prof = np.convolve(step, g(sigma_c), "same") - rho * np.convolve(step, g(k * sigma_c), "same")
    if pre_sigma > 0:
        prof = np.convolve(prof, g(pre_sigma), "same")
    inner = np.abs(x) < 20
    return float(-x[inner][np.argmin(prof[inner])])


def _recenter(strength: np.ndarray, img: np.ndarray, d: float, sigma: float) -> np.ndarray:
    """Sample ``strength`` ``d`` px from each pixel down the (smoothed) image gradient."""
    gray = as_gray(img)
    sm = cv2.GaussianBlur(gray, (0, 0), max(sigma, 1.0))
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3)
    mag = np.sqrt(gx * gx + gy * gy) + 1e-12
    h, w = gray.shape
    xs, ys = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    mx = (xs - d * gx / mag).astype(np.float32)
    my = (ys - d * gy / mag).astype(np.float32)
    return cv2.remap(strength.astype(np.float32), mx, my, cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)


def _xdog(img, *, mode="boundary", sigma=3.5, k=1.6, **kw):
    if mode == "ink":
        return filters.xdog(img, sigma=sigma, k=k, **kw)
    # the XDoG edge term: the negative lobe of G_sigma - G_{k sigma}, which the XDoG threshold
    # turns into ink
    gray = as_gray(sketchcore.checks.check_image(img))
    strength = np.maximum(gaussian(gray, sigma * k) - gaussian(gray, sigma), 0.0)
    if mode == "boundary":
        strength = _recenter(strength, img, dog_line_offset(0.0, sigma, 1.0, k), sigma)
    return _normalize(strength)


def _fdog(img, *, mode="boundary", gamma=1.0, **kw):
    params = dict(pre_sigma=2.0, sigma_c=2.5, sigma_m=3.0, rho=0.98, phi=30.0, etf_iterations=3) | kw
    if mode == "ink":
        return filters.fdog(img, **params)
    strength = np.maximum(-filters.fdog(img, threshold="none", **params), 0.0)
    if mode == "boundary":
        d = dog_line_offset(params["pre_sigma"], params["sigma_c"], params["rho"])
        strength = _recenter(strength, img, d, params["pre_sigma"])
    return _normalize(strength) ** gamma


def _canny(img, **kw):
    params = dict(sigma=3.5, output="strength") | kw
    return filters.canny(img, **params)


def _sobel(img, **kw):
    params = dict(sigma=3.0) | kw
    return filters.sobel(img, **params)[0]


def _learned(img, *, model=None, **kw):
    """The outline head of the Stage B translator (``model``: checkpoint path, default the
    shipped model). Soft outline probability, as the benchmark expects."""
    from gan import cached_translator

    return np.clip(cached_translator(model)(img)["outline"], 0, 1).astype(np.float32)


EDGE_METHODS: dict[str, Callable[..., np.ndarray]] = {
    "xdog": _xdog,
    "fdog": _fdog,
    "canny": _canny,
    "sobel": _sobel,
    "learned": _learned,
}


def edge_method(name: str) -> Callable[..., np.ndarray]:
    """Return the edge method called ``name`` (see :data:`EDGE_METHODS`)."""
    try:
        return EDGE_METHODS[name]
    except KeyError:
        raise ValueError(f"method must be one of {', '.join(map(repr, EDGE_METHODS))}, got {name!r}") from None
