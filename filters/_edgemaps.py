"""Edge-map post-processing: thinning by non-maximum suppression, and moving a DoG line
drawing's displaced line back onto the boundary it was drawn from."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import as_gray, check_gray, check_image, check_int, check_range
from ._gauss import gaussian

__all__ = ["thin_edges", "ridge_orientation", "nms_ridge", "dog_line_offset", "dog_edge_strength", "recenter_edges"]


def _blurred_gradient(image: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """3x3 Sobel derivatives (gx, gy) of ``image`` blurred with an OpenCV Gaussian of ``sigma``."""
    sm = cv2.GaussianBlur(image, (0, 0), sigma)
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3)
    return gx, gy


def _gradient(a: np.ndarray, axis: int) -> np.ndarray:
    """``np.gradient(a, axis=axis)`` (central differences, one-sided at the ends), and zeros
    along an axis of a single pixel, where NumPy refuses (a 1 x N strip has no vertical
    change): the learned style then draws one-pixel-thin images instead of failing."""
    if a.shape[axis] < 2:
        return np.zeros_like(a)
    return np.gradient(a, axis=axis)


def thin_edges(strength: np.ndarray, *, sigma: float = 1.0) -> np.ndarray:
    """Non-maximum suppression of a soft edge map: crisp one-pixel lines (Canny's thinning).

    A pixel is kept only where it is a maximum across the edge, along the gradient direction
    of the map blurred with ``sigma``, quantised to 4 directions; every other pixel becomes 0.

    Args:
        strength: float32 (H, W) edge strength in [0, 1] (brighter = more edge).
        sigma: Gaussian blur (px) of the map for a stable direction, in (0, 16].

    Returns:
        float32 (H, W): ``strength`` where it is a cross-edge maximum, else 0.

    Example:
        >>> import numpy as np
        >>> from filters import thin_edges
        >>> s = np.zeros((9, 9), np.float32); s[:, 3:6] = [0.5, 1.0, 0.5]
        >>> thin_edges(s)[4, 2:7].tolist()
        [0.0, 0.0, 1.0, 0.0, 0.0]
    """
    s = check_image(strength, name="strength", channels=(1,)).astype(np.float32)
    gx, gy = _blurred_gradient(s, check_range(sigma, "sigma", 0.0, 16.0, lo_open=True))
    ang = (np.rad2deg(np.arctan2(gy, gx)) + 180.0) % 180.0
    p = np.pad(s, 1, mode="edge")
    h, w = s.shape

    def at(dy, dx):
        return p[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]

    keep = np.zeros_like(s, bool)
    for lo, hi, (dy, dx) in ((0, 22.5, (0, 1)), (157.5, 180.1, (0, 1)), (22.5, 67.5, (1, 1)),
                             (67.5, 112.5, (1, 0)), (112.5, 157.5, (1, -1))):
        sel = (ang >= lo) & (ang < hi)
        keep |= sel & (s >= at(dy, dx)) & (s >= at(-dy, -dx))
    return np.where(keep, s, 0.0).astype(np.float32)


def ridge_orientation(strength: np.ndarray, *, radius: int = 4) -> np.ndarray:
    """Normal direction (radians in [0, pi)) of the ridges of a soft boundary map.

    The orientation of Dollar & Zitnick's structured edges NMS (``edgesNms`` with
    ``edgeOrient``, the NMS that BSDS benchmark code such as pyEdgeEval runs on soft maps): from
    the *second* derivatives of the map smoothed with a triangle filter of ``radius``. The
    gradient of the map itself (Canny's direction, :func:`thin_edges`) turns along the line
    where the ridge dips, so a weak stretch of an outline loses its pixels to the suppression
    and the line breaks; the curvature across the ridge does not turn there.

    Args:
        strength: float32 (H, W) in [0, 1].
        radius: triangle filter radius (px), in [1, 32].

    Returns:
        float32 (H, W): angle of the normal, ``(cos, sin)`` = ``(x, y)`` direction.
    """
    s = check_image(strength, name="strength", channels=(1,)).astype(np.float32)
    oy, ox = _smoothed_gradient(s, radius)
    return _normal(_gradient(ox, 1), _gradient(oy, 0), _gradient(oy, 1))


def _smoothed_gradient(s: np.ndarray, radius: int) -> tuple[np.ndarray, np.ndarray]:
    """(d/dy, d/dx) of ``s`` smoothed with the triangle filter of ``radius``."""
    r = check_int(radius, "radius", 1, 32)
    k = np.concatenate([np.arange(1, r + 2), np.arange(r, 0, -1)]).astype(np.float32)
    k /= k.sum()
    e = cv2.sepFilter2D(s, -1, k, k, borderType=cv2.BORDER_REFLECT)
    return _gradient(e, 0), _gradient(e, 1)


def _normal(oxx, oyy, oxy) -> np.ndarray:
    """The ridge normal's angle in [0, pi) from the second derivatives."""
    return np.mod(np.arctan(oyy * np.sign(-oxy) / (oxx + 1e-5)), np.pi).astype(np.float32)


def _gradient_at(a: np.ndarray, axis: int, ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """``_gradient(a, axis)[ys, xs]`` without the whole array: NumPy's central differences
    (one-sided at the ends) at the given pixels only, with its arithmetic."""
    n = a.shape[axis]
    if n < 2:
        return np.zeros(len(ys), a.dtype)
    i = ys if axis == 0 else xs
    lo, hi = np.maximum(i - 1, 0), np.minimum(i + 1, n - 1)
    at = (lambda j: a[j, xs]) if axis == 0 else (lambda j: a[ys, j])
    d = at(hi) - at(lo)
    inner = (i > 0) & (i < n - 1)
    d[inner] = d[inner] / 2.0
    return d


def _ridge_orientation_at(s: np.ndarray, radius: int, ys: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """``ridge_orientation(s, radius=radius)[ys, xs]``, the second derivatives at those pixels only."""
    oy, ox = _smoothed_gradient(s, radius)
    return _normal(_gradient_at(ox, 1, ys, xs), _gradient_at(oy, 0, ys, xs), _gradient_at(oy, 1, ys, xs))


def nms_ridge(strength: np.ndarray, *, radius: int = 4, margin: float = 1.01, floor: float = 0.0) -> np.ndarray:
    """Non-maximum suppression across the ridge normal of :func:`ridge_orientation`.

    A pixel is kept where ``margin * s`` is at least the map linearly interpolated one pixel
    either way along the normal (``edgesNms`` with ``r=1``; the border is not suppressed).
    Lines can come out two pixels wide where they run diagonally; thin them after
    thresholding (:func:`draw_lines` does, with ``skimage.morphology.thin``).

    Args:
        strength: float32 (H, W) in [0, 1].
        radius: smoothing radius of the orientation (px).
        margin: >= 1; a little above 1 keeps flat-topped ridges.
        floor: pixels below it are returned 0 without being tested (in [0, 1]; a threshold
            that comes next, as :func:`draw_lines`' hysteresis, makes them 0 anyway): the
            orientation and the neighbours are then computed at the rest only.

    Returns:
        float32 (H, W): ``strength`` where it is a maximum across the ridge (and at least
        ``floor``), else 0.

    Example:
        >>> import numpy as np
        >>> from filters import nms_ridge
        >>> s = np.zeros((9, 9), np.float32); s[:, 3:6] = [0.5, 1.0, 0.5]
        >>> nms_ridge(s)[4, 2:7].tolist()
        [0.0, 0.0, 1.0, 0.0, 0.0]
    """
    s = check_image(strength, name="strength", channels=(1,)).astype(np.float32)
    margin = check_range(margin, "margin", 1.0, 2.0)
    floor = check_range(floor, "floor", 0.0, 1.0)
    if floor > 0:
        return _nms_ridge_above(s, radius, margin, floor)
    o = ridge_orientation(s, radius=radius)
    ux, uy = np.cos(o), np.sin(o)
    h, w = s.shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    keep = np.ones((h, w), bool)
    for d in (1.0, -1.0):
        nb = cv2.remap(s, xx + d * ux, yy + d * uy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        keep &= s * margin >= nb
    return np.where(keep, s, 0.0).astype(np.float32)


def _nms_ridge_above(s: np.ndarray, radius: int, margin: float, floor: float) -> np.ndarray:
    """:func:`nms_ridge` at the pixels of at least ``floor`` (the same values there), 0 elsewhere."""
    ys, xs = np.nonzero(s >= floor)
    out = np.zeros(s.shape, np.float32)
    if not len(ys):
        return out
    o = _ridge_orientation_at(s, radius, ys, xs)
    ux, uy = np.cos(o), np.sin(o)
    sv = s[ys, xs]
    fx, fy = xs.astype(np.float32), ys.astype(np.float32)
    n, cols = len(ys), 1024  # the points as rows of a map (OpenCV's remap wants sides < 32767)
    rows = -(-n // cols)
    keep = np.ones(n, bool)
    for d in (1.0, -1.0):
        mx, my = np.zeros(rows * cols, np.float32), np.zeros(rows * cols, np.float32)
        mx[:n], my[:n] = fx + d * ux, fy + d * uy
        nb = cv2.remap(s, mx.reshape(rows, cols), my.reshape(rows, cols), cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_REPLICATE).ravel()[:n]
        keep &= sv * margin >= nb
    out[ys[keep], xs[keep]] = sv[keep]
    return out


def dog_line_offset(pre_sigma: float, sigma_c: float, rho: float, k: float = 1.6) -> float:
    """Distance (px) from a step edge to the minimum of its DoG response (the drawn line).

    The DoG line drawings (XDoG, FDoG) draw their line on the *dark side* of a step edge,
    about ``1.2 sigma_c`` plus the pre-smoothing away from it; this measures that distance on
    a 1D step profile: ``G_{sigma_c} - rho G_{k sigma_c}``, then blurred with ``pre_sigma``.

    Example:
        >>> from filters import dog_line_offset
        >>> 0.5 < dog_line_offset(0.0, 1.0, 0.99) < 5
        True
    """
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


def dog_edge_strength(image: np.ndarray, *, sigma: float, k: float = 1.6) -> np.ndarray:
    """The XDoG edge term: the negative lobe ``max(G_{k sigma} - G_sigma, 0)`` of the
    difference of Gaussians of the luminance, which the XDoG threshold turns into ink.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma, k: inner scale (px) and the ratio of the outer one, as in :func:`filters.xdog`.

    Returns:
        float32 (H, W) unnormalized strength >= 0, on the dark side of each edge.
    """
    gray = check_gray(image)
    return np.maximum(gaussian(gray, sigma * k) - gaussian(gray, sigma), 0.0)


def recenter_edges(strength: np.ndarray, image: np.ndarray, *, offset: float, sigma: float) -> np.ndarray:
    """Read ``strength`` ``offset`` px from each pixel down the (smoothed) image gradient, i.e.
    towards the dark side: a DoG line drawn ``offset`` px beside a boundary lands on it.

    Args:
        strength: (H, W) edge strength of ``image`` (e.g. :func:`dog_edge_strength`).
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1], the photo the strength came from.
        offset: the distance (px) to read from, e.g. :func:`dog_line_offset`.
        sigma: Gaussian scale (px) of the gradient's smoothing (at least 1 is used).

    Returns:
        float32 (H, W), bilinear samples of ``strength`` (borders replicated).
    """
    gray = as_gray(image)
    gx, gy = _blurred_gradient(gray, max(sigma, 1.0))
    mag = np.sqrt(gx * gx + gy * gy) + 1e-12
    h, w = gray.shape
    xs, ys = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    mx = (xs - offset * gx / mag).astype(np.float32)
    my = (ys - offset * gy / mag).astype(np.float32)
    return cv2.remap(strength.astype(np.float32), mx, my, cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)
