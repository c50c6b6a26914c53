"""filters._lines.thin: skimage.morphology.thin's pixels, from OpenCV's neighbour codes."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage.morphology import thin as skimage_thin

from filters._lines import thin


@pytest.mark.parametrize("seed", range(12))
def test_thin_gives_skimages_pixels(seed):
    rng = np.random.default_rng(seed)
    h, w = (int(v) for v in rng.integers(1, 160, 2))
    blob = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), float(rng.uniform(0.8, 3)))
    a = blob > rng.uniform(0.45, 0.55)
    assert (thin(a) == skimage_thin(a)).all()
    assert (thin(a, 1) == skimage_thin(a, 1)).all()


def test_thin_at_the_border_and_empty():
    a = np.ones((7, 9), bool)
    assert (thin(a) == skimage_thin(a)).all()
    assert not thin(np.zeros((5, 5), bool)).any()
    a = np.zeros((30, 40), bool)
    a[0:6, 30:40] = True  # touching two borders
    a[20:30, 0:3] = True
    assert (thin(a) == skimage_thin(a)).all()
    with pytest.raises(ValueError, match="2-D"):
        thin(np.zeros((3, 3, 3), bool))
