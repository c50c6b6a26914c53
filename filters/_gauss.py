"""Small OpenCV helpers shared by the filters."""

from __future__ import annotations

import cv2
import numpy as np


def gaussian(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with a kernel of radius ceil(3 sigma), reflect-101 borders."""
    if sigma <= 0:
        return image
    ksize = 2 * int(np.ceil(3.0 * sigma)) + 1
    return cv2.GaussianBlur(image, (ksize, ksize), sigmaX=sigma, sigmaY=sigma,
                            borderType=cv2.BORDER_REFLECT_101)
