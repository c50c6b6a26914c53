"""Soft boundary map -> drawn lines (filters._lines via the public filters names)."""

from __future__ import annotations

import numpy as np
import pytest

from filters import draw_lines, drop_short, link_gaps, nms_ridge, thin_edges


def _ring(h=64, w=64, r=20, width=3.0, gaps=()):
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    d = np.hypot(y - h / 2, x - w / 2)
    m = np.exp(-((d - r) ** 2) / (2 * (width / 2) ** 2)).astype(np.float32)
    ang = np.rad2deg(np.arctan2(y - h / 2, x - w / 2))
    for a0, a1 in gaps:
        m[(ang >= a0) & (ang < a1)] = 0.0
    return m


def _ring_with_a_dip(at, h=96, w=96, r=30, width=3.0, dip=0.42, span=25.0):
    """A soft ring whose strength dips to ``dip`` around the angle ``at`` (degrees): the weak
    stretch of an outline that an edge network gives where the photo's contrast drops."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    d = np.hypot(y - h / 2, x - w / 2)
    ang = np.rad2deg(np.arctan2(y - h / 2, x - w / 2)) % 360
    a = np.abs((ang - at + 180) % 360 - 180)
    amp = 1 - (1 - dip) * np.exp(-4 * (a / span) ** 2)
    return (amp * np.exp(-((d - r) ** 2) / (2 * (width / 2) ** 2))).astype(np.float32)


@pytest.mark.parametrize("at", [0, 30, 90, 160, 200, 250])
def test_ridge_nms_keeps_a_weak_stretch_that_gradient_nms_breaks(at):
    from skimage.filters import apply_hysteresis_threshold
    from skimage.measure import label

    m = _ring_with_a_dip(at)
    pieces = {f.__name__: label(apply_hysteresis_threshold(f(m), 0.3, 0.6), connectivity=2).max()
              for f in (thin_edges, nms_ridge)}
    assert pieces["nms_ridge"] == 1, pieces
    assert pieces["thin_edges"] >= 2, pieces  # the failure the ridge direction fixes
    ink = draw_lines(m, gap=0, min_length=0, width=0)  # the default nms="ridge", no linking
    assert label(ink > 0.5, connectivity=2).max() == 1
    assert label(draw_lines(m, gap=0, min_length=0, width=0, nms="gradient") > 0.5, connectivity=2).max() >= 2


def test_ridge_nms_lines_are_one_pixel_wide():
    m = _ring_with_a_dip(45)
    line = draw_lines(m, gap=0, min_length=0, width=0) > 0.5
    blocks = line[:-1, :-1] & line[1:, :-1] & line[:-1, 1:] & line[1:, 1:]
    assert line.sum() > 150 and not blocks.any()  # thinned: no 2x2 block of ink
    s = np.zeros((20, 30), np.float32)
    s[:, 10:15] = [0.2, 0.6, 1.0, 0.6, 0.2]
    t = nms_ridge(s)
    assert np.all(t[2:-2, 12] == 1.0) and not t[2:-2, [10, 11, 13, 14]].any()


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
                                        ({"gap": -1}, "gap"), ({"min_length": float("nan")}, "min_length"),
                                        ({"nms": "canny"}, "nms")])
def test_bad_parameters(kw, needle):
    with pytest.raises(ValueError, match=needle):
        draw_lines(np.zeros((8, 8), np.float32), **kw)


# --- pen strokes (filters.pen_lines, draw_lines(render="pen")) ---

def _line(h=40, w=80):
    c = np.zeros((h, w), bool)
    c[h // 2, 10:w - 10] = True
    return c


def test_pen_line_is_anti_aliased():
    from filters import pen_lines

    ink = pen_lines(_line(), np.full((40, 80), 0.7, np.float32), width=1.5)
    col = ink[:, 40]
    assert col[20] == pytest.approx(1.0)
    grey = (col > 0.02) & (col < 0.98)
    assert grey.sum() >= 2  # intermediate values on both sides of the stroke
    assert ink.dtype == np.float32 and ink.min() >= 0 and ink.max() <= 1


def test_pen_line_is_thicker_where_the_confidence_is_higher():
    from filters import pen_lines

    conf = np.zeros((40, 80), np.float32)
    conf[:, :40], conf[:, 40:] = 0.2, 1.0
    ink = pen_lines(_line(), conf, width=2.0, smooth=1.0, taper=0)
    weak, strong = ink[:, 20].sum(), ink[:, 60].sum()
    assert strong > weak + 0.5


def test_pen_line_tapers_at_open_ends_not_on_loops():
    import cv2

    from filters import pen_lines

    ink = pen_lines(_line(), np.ones((40, 80), np.float32), width=2.0, taper=8)
    assert ink[:, 11].sum() < ink[:, 40].sum() - 1  # narrower near the end
    loop = np.zeros((60, 60), np.uint8)
    cv2.circle(loop, (30, 30), 20, 1, 1)
    from skimage.morphology import thin

    ring = thin(loop > 0)
    ink2 = pen_lines(ring, np.ones((60, 60), np.float32), width=2.0, taper=8)
    sums = [ink2[30, :15].sum(), ink2[30, 45:].sum(), ink2[:15, 30].sum(), ink2[45:, 30].sum()]
    assert max(sums) - min(sums) < 0.5  # a closed loop has no end to taper


def test_pen_lines_bad_input():
    from filters import pen_lines

    with pytest.raises(ValueError, match="shape"):
        pen_lines(_line(), np.ones((10, 10), np.float32))
    with pytest.raises(ValueError, match="width"):
        pen_lines(_line(), np.ones((40, 80), np.float32), width=0)
    with pytest.raises(ValueError, match="render"):
        draw_lines(np.zeros((20, 20), np.float32), render="brush")
    assert pen_lines(np.zeros((5, 5), bool), np.zeros((5, 5), np.float32)).max() == 0


def test_draw_lines_pen_and_disc_keep_the_same_centerline():
    m = np.zeros((48, 64), np.float32)
    m[24, 8:56] = 0.9
    pen = draw_lines(m, min_length=4, render="pen")
    disc = draw_lines(m, min_length=4, render="disc")
    assert (pen[24, 12:52] > 0.9).all() and (disc[24, 12:52] > 0.9).all()
    assert pen[10].max() == 0 and disc[10].max() == 0


def _link_gaps_reference(lines, gap=6.0, cone=30.0, steps=6):
    """The one-end-at-a-time loop that link_gaps replaced (kept to check it bit for bit)."""
    import cv2
    from skimage.measure import label

    skel = np.asarray(lines, bool).copy()
    lab = label(skel, connectivity=2)
    out = skel.astype(np.uint8)
    r = int(np.ceil(gap))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    dist = np.hypot(yy, xx)
    h, w = skel.shape
    n = cv2.filter2D(skel.astype(np.uint8), -1, np.ones((3, 3), np.float32), borderType=cv2.BORDER_CONSTANT)
    for y, x in np.argwhere(skel & (n == 2)):
        path, seen, cy, cx = [(y, x)], {(y, x)}, y, x
        for _ in range(steps):
            nxt = next(((cy + a, cx + b) for a in (-1, 0, 1) for b in (-1, 0, 1)
                        if (cy + a, cx + b) not in seen and 0 <= cy + a < h and 0 <= cx + b < w
                        and skel[cy + a, cx + b]), None)
            if nxt is None:
                break
            seen.add(nxt)
            path.append(nxt)
            cy, cx = nxt
        d = np.array(path[0], float) - np.array(path[-1], float)
        if len(path) < 3 or np.hypot(*d) == 0:
            continue
        t = d / np.hypot(*d)
        y0, y1, x0, x1 = max(0, y - r), min(h, y + r + 1), max(0, x - r), min(w, x + r + 1)
        sl = (slice(y0 - y + r, y1 - y + r), slice(x0 - x + r, x1 - x + r))
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = (yy[sl] * t[0] + xx[sl] * t[1]) / dist[sl]
        win = lab[y0:y1, x0:x1]
        ok = (win > 0) & (win != lab[y, x]) & (dist[sl] <= gap) & (dist[sl] > 0) & (cos >= np.cos(np.deg2rad(cone)))
        if ok.any():
            ty, tx = np.unravel_index(np.argmin(np.where(ok, dist[sl], np.inf)), ok.shape)
            cv2.line(out, (int(x), int(y)), (int(x0 + tx), int(y0 + ty)), 1, 1)
    return out.astype(bool)


@pytest.mark.parametrize("seed", range(4))
def test_link_gaps_matches_the_one_end_at_a_time_loop(seed):
    from skimage.morphology import skeletonize

    from scipy import ndimage as ndi

    rng = np.random.default_rng(seed)
    smooth = ndi.gaussian_filter(rng.random((90, 110)), 2.0)
    ridges = skeletonize(smooth > np.quantile(smooth, 0.6)) & (rng.random((90, 110)) > 0.08)  # broken lines
    for gap, cone in [(6.0, 30.0), (10.0, 60.0), (2.5, 10.0)]:
        np.testing.assert_array_equal(link_gaps(ridges, gap=gap, cone=cone), _link_gaps_reference(ridges, gap, cone))
