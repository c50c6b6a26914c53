"""Tone maps: edge-preserving smoothing and quantised shading levels."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import check_gray, check_image, check_in, check_int, check_range

__all__ = ["guided_filter", "tone_map"]


def guided_filter(image: np.ndarray, guide: np.ndarray, *, radius: int = 8, eps: float = 1e-2):
    """Gray guided filter of He, Sun & Tang (2013) with O(1) box filters (OpenCV).

    Args:
        image: float32 (H, W) to smooth, [0, 1].
        guide: float32 (H, W) guidance image, [0, 1] (often ``image`` itself).
        radius: box radius, pixels, integer in [1, 1024] (box filters cost the same at any
            radius).
        eps: regularization (variance units), in (0, 1000]; larger smooths more across weak
            edges.

    Returns:
        float32 (H, W).

    Reference: K. He, J. Sun, X. Tang, "Guided Image Filtering", IEEE TPAMI 35(6), 2013.
    doi:10.1109/TPAMI.2012.213
    """
    radius = check_int(radius, "radius", 1, 1024)
    eps = check_range(eps, "eps", 0.0, 1000.0, lo_open=True)
    image = check_image(image, channels=(1,))
    guide = check_image(guide, name="guide", channels=(1,))
    if image.shape != guide.shape:
        raise ValueError(f"image and guide must be (H, W) of one shape, got {image.shape} and {guide.shape}")
    k = (2 * radius + 1, 2 * radius + 1)

    def box(a):
        return cv2.boxFilter(a, -1, k, borderType=cv2.BORDER_REFLECT)

    mi, mp = box(guide), box(image)
    cov = box(guide * image) - mi * mp
    var = box(guide * guide) - mi * mi
    a = cov / (var + eps)
    b = mp - a * mi
    return (box(a) * guide + box(b)).astype(np.float32)


def tone_map(
    image: np.ndarray,
    *,
    smoothing: str = "guided",
    radius: int = 8,
    strength: float = 0.02,
    levels: int = 4,
    softness: float = 0.15,
    gamma: float = 1.0,
) -> np.ndarray:
    """Tone (shading) ink map: smoothed luminance, quantised into a few tone levels.

    The luminance is smoothed with an edge-preserving filter (``"guided"``, He et al. 2013,
    or ``"bilateral"``, Tomasi & Manduchi 1998) and quantised into ``levels`` bands with
    the soft quantisation of Winnemöller, Olsen & Gooch (2006), which keeps band borders
    smooth: ``q(x) = q_nearest + (delta / 2) tanh((x - q_nearest) / (softness delta))``.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        smoothing: ``"guided"``, ``"bilateral"`` or ``"none"``.
        radius: filter radius, pixels, integer in [1, 64] (``"bilateral"``: [1, 16], its
            cost grows with the square of the radius).
        strength: guided: eps (variance units); bilateral: sigma of the range kernel
            (luminance units) is ``sqrt(strength)``; in (0, 1000].
        levels: number of tone levels, integer in [2, 256], or 0 for no quantisation.
        softness: width of band transitions relative to a band, in [0, 100] (0 = hard steps).
        gamma: tone curve applied to the ink before returning, in (0, 100] (> 1 lightens the
            shading).

    Returns:
        float32 (H, W) tone ink map in [0, 1] (1 = darkest shading).

    Reference: H. Winnemöller, S. C. Olsen, B. Gooch, "Real-Time Video Abstraction",
    SIGGRAPH 2006. doi:10.1145/1179352.1142018

    Example:
        >>> import numpy as np
        >>> from filters import tone_map
        >>> ramp = np.tile(np.linspace(0, 1, 64, dtype=np.float32), (8, 1))
        >>> t = tone_map(ramp, levels=4, softness=0)
        >>> len(np.unique(np.round(t, 3)))
        4
    """
    check_in(smoothing, "smoothing", ("guided", "bilateral", "none"))
    radius = check_int(radius, "radius", 1, 16 if smoothing == "bilateral" else 64)
    strength = check_range(strength, "strength", 0.0, 1000.0, lo_open=True)
    levels = check_int(levels, "levels", 0, 256)
    if levels == 1:
        raise ValueError("levels must be 0 (no quantisation) or in [2, 256], got 1")
    softness = check_range(softness, "softness", 0.0, 100.0)
    gamma = check_range(gamma, "gamma", 0.0, 100.0, lo_open=True)
    img = check_gray(image)
    if smoothing == "guided":
        lum = guided_filter(img, img, radius=radius, eps=strength)
    elif smoothing == "bilateral":
        lum = cv2.bilateralFilter(img, 2 * radius + 1, float(np.sqrt(strength)), radius / 2.0)
    else:
        lum = img
    lum = np.clip(lum, 0.0, 1.0)
    if levels >= 2:
        delta = 1.0 / (levels - 1)
        q = np.round(lum / delta) * delta
        if softness > 0:
            lum = q + 0.5 * delta * np.tanh((lum - q) / (softness * delta))
        else:
            lum = q
    ink = np.clip(1.0 - lum, 0.0, 1.0) ** gamma
    return ink.astype(np.float32)
