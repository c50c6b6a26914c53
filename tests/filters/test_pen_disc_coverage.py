"""The pen's disc coverage scattered from the centreline pixels (filters._lines._disc_coverage)
gives, bit for bit, the ink of one Euclidean distance transform per quarter-pixel level, which
it replaced for thin pens; wide pens still take the transforms."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from filters import pen_lines
from filters._lines import _disc_coverage


def _per_level(r):
    ink = np.zeros(r.shape, np.float32)
    for lv in np.arange(0.25, float(r.max()) + 0.25, 0.25):
        src = r >= lv - 1e-6
        if not src.any():
            break
        d = cv2.distanceTransform((~src).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        ink = np.maximum(ink, np.clip(np.float32(lv + 0.5) - d, 0, 1))
    return ink


@pytest.mark.parametrize("top", [0.3, 1.0, 1.5, 2.6, 6.0])
def test_the_same_ink_as_a_transform_per_level(top):
    rng = np.random.default_rng(int(top * 10))
    for _ in range(8):
        h, w = rng.integers(3, 90, 2)
        skel = rng.random((h, w)) < rng.uniform(0.01, 0.3)
        skel[0, 0] = skel[-1, -1] = True  # discs cut by the border
        r = np.where(skel, rng.uniform(0.25, top, (h, w)), 0.0).astype(rng.choice([np.float32, np.float64]))
        r[skel & (rng.random((h, w)) < 0.2)] = 0.25 * rng.integers(1, 4 * top + 1)  # exact levels
        assert np.array_equal(_disc_coverage(skel, r), _per_level(r))


def test_pen_lines_on_a_drawing_is_unchanged(monkeypatch):
    y, x = np.mgrid[0:160, 0:200]
    skel = np.zeros((160, 200), bool)
    for k in range(6):
        skel |= np.abs(np.hypot(y - 80, x - 30 * k - 20) - 12 - 3 * k) < 0.5
    conf = np.clip(np.sin(x / 17.0) * np.cos(y / 11.0) * 0.5 + 0.5, 0, 1).astype(np.float32)
    for width in (0.8, 1.5, 3.0):
        ink = pen_lines(skel, conf, width=width)
        assert ink.max() == 1 and ink.dtype == np.float32
        with monkeypatch.context() as m:  # the same call through the per-level transforms
            m.setattr("filters._lines._disc_coverage", lambda s, rr: _per_level(rr))
            assert np.array_equal(pen_lines(skel, conf, width=width), ink)
