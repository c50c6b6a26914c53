"""XDoG: the eXtended Difference-of-Gaussians operator."""

from __future__ import annotations

import numpy as np

from sketchcore.checks import (SIGMA_MAX, check_gray, check_in, check_range, check_sigma,
                      gaussian_ksize)
from ._gauss import gaussian

__all__ = ["xdog", "dog"]


def _check_dog(sigma, k, p):
    sigma = check_sigma(sigma, "sigma")
    k = check_range(k, "k", 1.0, 10.0, lo_open=True)
    if sigma * k > 4 * SIGMA_MAX:
        raise ValueError(f"k * sigma (the outer scale) must be <= {4 * SIGMA_MAX:g} px, "
                         f"got k={k!r}, sigma={sigma!r}")
    gaussian_ksize(sigma * k, "k * sigma")
    p = check_range(p, "p", 0.0, 1000.0)
    return sigma, k, p


def dog(image: np.ndarray, *, sigma: float = 0.8, k: float = 1.6, p: float = 20.0) -> np.ndarray:
    """The sharpened difference of Gaussians ``(1 + p) G_sigma - p G_{k sigma}`` of the luminance.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma: scale of the inner Gaussian, pixels, in (0, 64].
        k: ratio of the outer to the inner scale, in (1, 10] (1.6 approximates the Laplacian
            of Gaussian); the outer scale ``k * sigma`` must be at most 256 px.
        p: sharpening strength (Winnemöller et al. 2012, eq. 5), in [0, 1000].

    Returns:
        float32 (H, W), roughly in [0, 1] with over/undershoot at edges (not clipped).
    """
    sigma, k, p = _check_dog(sigma, k, p)
    img = check_gray(image)
    g1 = gaussian(img, sigma)  # new float32 arrays (sigma > 0): free to change in place
    g2 = gaussian(img, sigma * k, "k * sigma")
    # (1 + p) g1 - p g2, in place: the same float32 operations as the expression, no temporaries
    g1 *= 1.0 + p
    g2 *= p
    g1 -= g2
    return g1


def xdog(
    image: np.ndarray,
    *,
    sigma: float = 0.8,
    k: float = 1.6,
    p: float = 20.0,
    epsilon: float = 0.7,
    phi: float = 10.0,
    threshold: str = "soft",
) -> np.ndarray:
    """XDoG ink map of Winnemöller, Kyprianidis & Olsen (2012).

    The sharpened DoG ``S = (1 + p) G_sigma - p G_{k sigma}`` of the luminance is thresholded
    with ``T(u) = 1 if u >= epsilon else 1 + tanh(phi (u - epsilon))`` (``"soft"``), or with a
    plain step at ``epsilon`` (``"hard"``). ``T`` is the paper-white image; the returned ink
    map is ``1 - T``.

    Reference: H. Winnemöller, J. E. Kyprianidis, S. C. Olsen, "XDoG: An eXtended
    difference-of-Gaussians compendium including advanced image stylization",
    Computers & Graphics 36(6), 2012. doi:10.1016/j.cag.2012.03.004

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma: inner Gaussian scale, pixels, in (0, 64].
        k: outer/inner scale ratio, in (1, 10]; ``k * sigma`` at most 256 px.
        p: sharpening, in [0, 1000]. Larger values give stronger dark regions (tone), small
            values give thin lines.
        epsilon: threshold level on the sharpened image, in luminance units, in [-1000, 1000].
        phi: steepness of the soft ramp, in (0, 10000]; ignored for ``threshold="hard"``.
        threshold: ``"soft"`` (tanh ramp, anti-aliased) or ``"hard"`` (binary).

    Returns:
        float32 (H, W) ink map in [0, 1] (1 = full ink).

    Example:
        >>> import numpy as np
        >>> from filters import xdog
        >>> img = np.ones((32, 32), np.float32); img[:, 16:] = 0.2
        >>> ink = xdog(img)
        >>> ink.shape, ink.dtype, float(ink[:, :10].max()) == 0.0
        ((32, 32), dtype('float32'), True)
    """
    check_in(threshold, "threshold", ("soft", "hard"))
    phi = check_range(phi, "phi", 0.0, 1e4, lo_open=True)
    epsilon = check_range(epsilon, "epsilon", -1e3, 1e3)
    _check_dog(sigma, k, p)
    s = dog(image, sigma=sigma, k=k, p=p)
    if threshold == "hard":
        ink = (s < epsilon).astype(np.float32)
    else:
        # 1 - (1 + tanh(phi (s - epsilon))) where s < epsilon, 0 (paper) elsewhere, in place on
        # s: min(s - epsilon, 0) is 0 on the paper and 1 - (1 + tanh 0) = 0 there, so one pass
        # over the whole image gives the same float32 values as the masked expression without
        # the boolean mask and the fancy indexing (3x the time)
        ink = np.subtract(s, np.float32(epsilon), out=s)
        np.minimum(ink, np.float32(0.0), out=ink)
        ink *= np.float32(phi)
        np.tanh(ink, out=ink)
        ink += np.float32(1.0)
        np.subtract(np.float32(1.0), ink, out=ink)
    return np.clip(ink, 0.0, 1.0, out=ink)
