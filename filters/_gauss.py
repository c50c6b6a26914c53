"""Small OpenCV helpers shared by the filters."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import gaussian_ksize


def gaussian(image: np.ndarray, sigma: float, name: str = "sigma") -> np.ndarray:
    """Gaussian blur with a kernel of radius ceil(3 sigma), reflect-101 borders.

    ``sigma <= 0`` returns the image unchanged; a kernel wider than
    :data:`sketchcore.checks.KERNEL_MAX` is refused with a ValueError naming ``name`` (callers
    check their parameters against ``SIGMA_MAX`` first; this bounds derived scales too).
    """
    if sigma <= 0:
        return image
    ksize = gaussian_ksize(sigma, name)
    return cv2.GaussianBlur(image, (ksize, ksize), sigmaX=sigma, sigmaY=sigma,
                            borderType=cv2.BORDER_REFLECT_101)
