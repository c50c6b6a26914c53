"""Soft boundary map -> drawn lines (filters._lines via the public filters names)."""

from __future__ import annotations

import numpy as np
import pytest

from filters import draw_lines, drop_short, link_gaps, thin_edges


def _ring(h=64, w=64, r=20, width=3.0, gaps=()):
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    d = np.hypot(y - h / 2, x - w / 2)
    m = np.exp(-((d - r) ** 2) / (2 * (width / 2) ** 2)).astype(np.float32)
    ang = np.rad2deg(np.arctan2(y - h / 2, x - w / 2))
    for a0, a1 in gaps:
        m[(ang >= a0) & (ang < a1)] = 0.0
    return m


def test_thin_edges_gives_one_pixel_lines():
    m = np.zeros((20, 30), np.float32)
    m[:, 10:15] = [0.2, 0.6, 1.0, 0.6, 0.2]
    t = thin_edges(m)
    assert np.all(t[2:-2, 12] == 1.0) and not t[2:-2, [10, 11, 13, 14]].any()


def test_link_gaps_bridges_along_the_tangent_only():
    lines = np.zeros((30, 60), bool)
    lines[15, 5:25] = True
    lines[15, 29:50] = True      # 4 px gap straight ahead: bridged
    lines[3, 26] = True          # off-axis crumb: not a target
    out = link_gaps(lines, gap=6)
    assert out[15, 5:50].all()
    far = np.zeros((30, 60), bool)
    far[15, 5:20] = True
    far[15, 35:50] = True        # 15 px gap: left alone
    assert not link_gaps(far, gap=6)[15, 25]
    side = np.zeros((30, 60), bool)
    side[15, 5:25] = True
    side[5:12, 27] = True        # beside the end but outside the 30 degree cone
    assert not link_gaps(side, gap=12)[13, 26]


def test_drop_short_removes_crumbs():
    a = np.zeros((20, 20), bool)
    a[2, 2:14] = True
    a[10, 10:13] = True
    out = drop_short(a, min_length=5)
    assert out[2, 2:14].all() and not out[10, 10:13].any()


def test_draw_lines_closes_a_ring_with_gaps():
    m = _ring(gaps=[(10, 16), (100, 105), (-80, -75)])
    ink = draw_lines(m, low=0.3, high=0.6, gap=8, min_length=10, width=1.0)
    from skimage.measure import label

    lab = label(ink > 0.5, connectivity=2)
    assert lab.max() == 1  # one piece: the gaps were bridged
    y, x = np.mgrid[0:64, 0:64]
    inside = np.hypot(y - 32, x - 32) < 14
    assert not (ink[inside] > 0.5).any()


def test_line_weight_follows_confidence():
    m = np.zeros((40, 60), np.float32)
    m[10, 5:55] = 1.0
    m[30, 5:55] = 0.35
    ink = draw_lines(m, low=0.3, high=0.34, width=3.0, min_length=4)
    assert (ink[:20] > 0.5).sum() > 1.5 * (ink[20:] > 0.5).sum()


@pytest.mark.parametrize("kw,needle", [({"low": 0.7, "high": 0.5}, "low < high"), ({"width": 99}, "width"),
                                        ({"gap": -1}, "gap"), ({"min_length": float("nan")}, "min_length")])
def test_bad_parameters(kw, needle):
    with pytest.raises(ValueError, match=needle):
        draw_lines(np.zeros((8, 8), np.float32), **kw)
