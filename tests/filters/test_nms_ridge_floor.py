"""nms_ridge with a floor computes the ridge test only at the pixels above it, with the same
values there as the whole-map test, and the drawing that passes its low threshold as the floor
is unchanged."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from filters import draw_lines, nms_ridge
from filters import _lines


def _soft_map(h, w, seed):
    rng = np.random.default_rng(seed)
    m = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), 2.0)
    m = (m - m.min()) / max(float(np.ptp(m)), 1e-6)
    y, x = np.mgrid[0:h, 0:w]
    m = np.maximum(m * 0.5, np.exp(-((np.hypot(y - h / 2, x - w / 3) - min(h, w) / 4) ** 2) / 4))
    return m.astype(np.float32)


@pytest.mark.parametrize("shape", [(1, 7), (2, 2), (5, 1), (37, 53), (120, 90)])
@pytest.mark.parametrize("floor", [0.05, 0.3, 0.9])
def test_the_same_values_above_the_floor(shape, floor):
    s = _soft_map(*shape, seed=shape[0] * 7 + shape[1])
    whole = nms_ridge(s)
    cut = nms_ridge(s, floor=floor)
    assert cut.dtype == np.float32 and cut.shape == s.shape
    above = s >= floor
    assert np.array_equal(cut[above], whole[above])
    assert not cut[~above].any()


def test_more_points_than_one_map_row_holds():
    s = _soft_map(400, 300, seed=3)  # 120,000 candidates: several rows of the remap's map
    assert np.array_equal(nms_ridge(s, floor=1e-6)[s >= 1e-6], nms_ridge(s)[s >= 1e-6])


def test_the_drawing_is_unchanged(monkeypatch):
    s = _soft_map(160, 220, seed=11)
    fast = draw_lines(s)
    monkeypatch.setattr(_lines, "nms_ridge", lambda m, floor=0.0: nms_ridge(m))
    assert np.array_equal(draw_lines(s), fast)


def test_a_bad_floor_is_refused():
    with pytest.raises(ValueError, match="floor"):
        nms_ridge(np.zeros((4, 4), np.float32), floor=1.5)
