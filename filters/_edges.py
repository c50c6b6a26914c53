"""Gradient edge detectors: Sobel and Canny."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import check_gray, check_in, check_range, check_sigma
from ._gauss import gaussian

__all__ = ["sobel", "canny"]


def sobel(image: np.ndarray, *, sigma: float = 0.0, normalize: str = "max"):
    """Sobel gradient magnitude and orientation of the luminance.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma: optional Gaussian pre-smoothing scale, pixels, in [0, 64] (0 = none).
        normalize: ``"max"`` scales the magnitude so that its maximum is 1 (an ink/edge
            map in [0, 1]); ``"none"`` returns the raw magnitude in luminance units per pixel
            (the 3x3 Sobel kernels are divided by 8, so a unit step gives 0.5).

    Returns:
        (magnitude, orientation): float32 (H, W) each. Orientation is the gradient angle in
        radians, ``atan2(gy, gx)`` in (-pi, pi], with y pointing down.

    Reference: I. Sobel, G. Feldman, "A 3x3 isotropic gradient operator for image
    processing", 1968.

    Example:
        >>> import numpy as np
        >>> from filters import sobel
        >>> img = np.zeros((16, 16), np.float32); img[:, 8:] = 1
        >>> mag, ang = sobel(img)
        >>> float(mag.max()), float(ang[8, 8])
        (1.0, 0.0)
    """
    sigma = check_sigma(sigma, "sigma", allow_zero=True)
    check_in(normalize, "normalize", ("max", "none"))
    img = check_gray(image)
    img = gaussian(img, sigma)
    gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8, borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8, borderType=cv2.BORDER_REFLECT_101)
    # NumPy, not cv2.cartToPolar/magnitude: those round differently with buffer alignment
    mag = np.sqrt(gx * gx + gy * gy)
    ang = np.arctan2(gy, gx).astype(np.float32)
    if normalize == "max":
        m = float(mag.max())
        mag = mag / m if m > 0 else mag
    return mag.astype(np.float32), ang


def canny(
    image: np.ndarray,
    *,
    sigma: float = 2.0,
    low: float | None = None,
    high: float | None = None,
    high_quantile: float = 0.85,
    low_ratio: float = 0.4,
    output: str = "binary",
):
    """Canny edges with thresholds chosen automatically from the gradient statistics.

    The luminance is smoothed with a Gaussian of scale ``sigma``; the hysteresis thresholds
    default to the ``high_quantile`` quantile of the non-zero gradient magnitudes and
    ``low_ratio`` times that, so the detector adapts to the contrast of each photo.

    Reference: J. Canny, "A Computational Approach to Edge Detection", IEEE TPAMI 8(6), 1986.
    doi:10.1109/TPAMI.1986.4767851

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma: Gaussian scale, pixels, in (0, 64].
        low, high: explicit hysteresis thresholds on the gradient magnitude (luminance units
            per pixel, Sobel/8 scale), each in [0, 100] with ``low <= high`` (the magnitude
            of an image in [0, 1] never exceeds sqrt(2), so ``high > 1.5`` finds no edges);
            both ``None`` for automatic.
        high_quantile: quantile in (0, 1) for the automatic high threshold.
        low_ratio: low/high threshold ratio in (0, 1].
        output: ``"binary"`` for the {0, 1} edge map, ``"strength"`` for the edge pixels
            weighted by their normalized gradient magnitude (a soft map for PR curves).

    Returns:
        float32 (H, W) edge/ink map in [0, 1].

    Example:
        >>> import numpy as np
        >>> from filters import canny
        >>> img = np.zeros((32, 32), np.float32); img[:, 16:] = 1
        >>> e = canny(img)
        >>> bool(e[:, 14:18].any()), bool(e[:, :10].any())
        (True, False)
    """
    sigma = check_sigma(sigma, "sigma")
    high_quantile = check_range(high_quantile, "high_quantile", 0.0, 1.0, lo_open=True, hi_open=True)
    low_ratio = check_range(low_ratio, "low_ratio", 0.0, 1.0, lo_open=True)
    check_in(output, "output", ("binary", "strength"))
    if (low is None) != (high is None):
        raise ValueError("give both low and high thresholds, or neither")
    if high is not None:
        low = check_range(low, "low", 0.0, 100.0)
        high = check_range(high, "high", 0.0, 100.0, lo_open=True)
        if low > high:
            raise ValueError(f"low must be <= high, got low={low!r}, high={high!r}")
    img = check_gray(image)
    sm = gaussian(img, sigma)
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8, borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8, borderType=cv2.BORDER_REFLECT_101)
    mag = np.sqrt(gx * gx + gy * gy)  # not cv2.magnitude (alignment-dependent rounding)
    if high is None:
        nz = mag[mag > 1e-6]
        if nz.size == 0:
            return np.zeros_like(img)
        # below the maximum, so that a clean step (all magnitudes equal) still passes
        high = min(float(np.quantile(nz, high_quantile)), 0.95 * float(nz.max()))
        low = low_ratio * high
    # OpenCV's Canny takes int16 derivatives; scale so that thresholds keep their precision.
    scale = 2000.0
    dx, dy = gx * scale, gy * scale
    np.clip(dx, -32767, 32767, out=dx)  # in place: the same values, one temporary fewer each
    np.clip(dy, -32767, 32767, out=dy)
    dx, dy = dx.astype(np.int16), dy.astype(np.int16)
    edges = cv2.Canny(dx, dy, low * scale, high * scale, L2gradient=True) > 0
    if output == "binary":
        return edges.astype(np.float32)
    m = float(mag.max())
    return np.where(edges, mag / m if m > 0 else 0.0, 0.0).astype(np.float32)
