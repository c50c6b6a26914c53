"""Tone as evenly spaced streamlines (Jobard & Lefer): vectorize._streamlines.streamline_hatch."""

import doctest

import numpy as np
import pytest
from scipy.spatial import cKDTree

import vectorize._streamlines as streamlines_module
from vectorize._hatch import pen_spacing
from vectorize._streamlines import CROSS_TONE, separation, streamline_hatch
from vectorize.bezier import evaluate


def _radial(n):
    """Tangents of circles around the image's centre."""
    y, x = np.mgrid[0:n, 0:n].astype(np.float64) + 0.5
    dx, dy = x - n / 2, y - n / 2
    r = np.hypot(dx, dy)
    r[r == 0] = 1.0
    return np.stack([-dy / r, dx / r], -1).astype(np.float32)


def _constant(h, w, tx, ty):
    flow = np.zeros((h, w, 2), np.float32)
    flow[..., 0], flow[..., 1] = tx, ty
    return flow


def _chain_points(s, idx, k=9):
    """Points every 1/(k-1) of each stroke of one chain, in order: (m, 2)."""
    t = np.linspace(0, 1, k, dtype=np.float32)[:, None]
    return evaluate(s.control[idx][None], t).transpose(1, 0, 2).reshape(-1, 2)


def _families(s):
    """Chain index arrays of each family (family 1's streamlines come first)."""
    chains = s.chains()
    n1 = s.meta["streamlines"][0]
    return [chains[:n1], chains[n1:]]


def _min_gap(s, chains):
    """The smallest distance between points of two different chains."""
    pts = [_chain_points(s, c) for c in chains]
    allp = np.concatenate(pts)
    lab = np.concatenate([np.full(len(p), i) for i, p in enumerate(pts)])
    d, j = cKDTree(allp).query(allp, k=40)
    other = lab[j] != lab[:, None]
    return float(np.where(other, d, np.inf).min())


def _min_self_gap(s, chains, arc):
    """The smallest distance between points of one chain at least ``arc`` px apart along it."""
    best = np.inf
    for c in chains:
        p = _chain_points(s, c)
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        d = np.linalg.norm(p[:, None] - p[None], axis=-1)
        far = np.abs(along[:, None] - along[None]) >= arc
        if far.any():
            best = min(best, float(d[far].min()))
    return best


def test_radial_field_gives_long_continuous_arcs_kept_apart():
    n, value, spacing, min_length = 128, 0.6, 3.0, 10.0
    s = streamline_hatch(np.full((n, n), value, np.float32), _radial(n), spacing=spacing,
                         min_length=min_length, families=2)
    assert len(s) and set(s.layer) == {3} and np.allclose(s.radius, 0.5)
    assert s.meta["height"] == n and s.meta["width"] == n
    assert sum(s.meta["streamlines"]) == s.n_chains and all(c > 5 for c in s.meta["streamlines"])
    lengths = []
    for c in s.chains():
        ctrl = s.control[c]
        assert np.array_equal(ctrl[1:, 0], ctrl[:-1, 2])  # one continuous curve
        chord = float(np.linalg.norm(ctrl[:, 2] - ctrl[:, 0], axis=1).sum())
        assert chord >= 0.95 * min_length  # no short ticks (chords are a bit shorter than the arc)
        lengths.append(chord)
    fam1, fam2 = _families(s)
    assert np.median(lengths[:len(fam1)]) > 20  # circles: most lines are long arcs
    # the separation: no two streamlines of one family nearer than d_test
    d_test1 = 0.5 * float(separation(value, spacing))
    d_test2 = 0.5 * float(separation(value, spacing, min_tone=CROSS_TONE))
    assert _min_gap(s, fam1) >= 0.9 * d_test1
    assert _min_gap(s, fam2) >= 0.9 * d_test2
    # nor a circle closer to itself: the loop closes with a gap
    assert _min_self_gap(s, fam1, 4 * d_test1) >= 0.9 * d_test1
    # family 1 follows the circles: every stroke's chord is about perpendicular to the radius
    ctrl = s.control[np.concatenate(fam1)]
    mid, d = ctrl[:, 1] - n / 2, ctrl[:, 2] - ctrl[:, 0]
    far = np.linalg.norm(mid, axis=1) > 8
    cos = np.abs((mid * d).sum(1)) / (np.linalg.norm(mid, axis=1) * np.linalg.norm(d, axis=1) + 1e-9)
    assert np.median(cos[far]) < 0.1


@pytest.mark.parametrize("value", [0.2, 0.6, 1.0])
def test_flat_tone_and_straight_flow_give_whole_lines_d_sep_apart(value):
    h, w = 60, 80
    s = streamline_hatch(np.full((h, w), value, np.float32), _constant(h, w, 1.0, 0.0), spacing=2.0, families=1)
    assert np.allclose(s.control[:, :, 1], s.control[:, :1, 1], atol=1e-4)  # horizontal chains
    ys = np.sort(s.control[[c[0] for c in s.chains()], 0, 1])
    assert np.allclose(np.diff(ys), separation(value, 2.0), atol=1e-3)
    assert s.meta["mean_length"] == pytest.approx(w - 0.5, abs=0.6)  # across the image


def _stays_in(mask, pts, slack=0.5):
    """Whether every point lies within ``slack`` px of a pixel of the mask."""
    h, w = mask.shape
    ok = np.zeros(len(pts), bool)
    for ox in (-slack, 0.0, slack):
        for oy in (-slack, 0.0, slack):
            ix = np.clip(np.floor(pts[:, 0] + ox).astype(int), 0, w - 1)
            iy = np.clip(np.floor(pts[:, 1] + oy).astype(int), 0, h - 1)
            ok |= mask[iy, ix]
    return bool(ok.all())


def test_no_hatching_outside_the_region_nor_across_it():
    h, w = 80, 120
    y, x = np.mgrid[0:h, 0:w] + 0.5
    left = (x - 32) ** 2 + (y - 40) ** 2 < 26 ** 2
    right = (x - 88) ** 2 + (y - 40) ** 2 < 26 ** 2  # a 4 px gap between the two discs
    region = left | right
    tone = np.full((h, w), 0.7, np.float32)
    for flow in (_constant(h, w, 1.0, 0.0), _constant(h, w, 0.6, 0.8)):
        s = streamline_hatch(tone, flow, spacing=2.0, region=region, families=2)
        assert s.n_chains > 10
        for c in s.chains():
            pts = _chain_points(s, c)
            assert _stays_in(region, pts)
            assert _stays_in(left, pts) or _stays_in(right, pts)  # no line crosses the gap


def _length_by_x(s, w, bins):
    """Length of hatching whose x falls in each of ``bins`` equal column bands."""
    total = np.zeros(bins)
    for c in s.chains():
        p = _chain_points(s, c)
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        mx = 0.5 * (p[1:, 0] + p[:-1, 0])
        np.add.at(total, np.clip((mx / w * bins).astype(int), 0, bins - 1), seg)
    return total


def test_tone_ramp_gives_more_line_where_darker_and_none_below_min_tone():
    h, w, min_tone = 80, 200, 0.05
    tone = np.tile(((np.arange(w) + 0.5) / w).astype(np.float32), (h, 1))  # 0 left -> 1 right
    s = streamline_hatch(tone, _constant(h, w, 1.0, 0.0), spacing=2.0, min_tone=min_tone, families=1)
    q = _length_by_x(s, w, 4)
    assert q[3] > 1.8 * q[0] and q[3] >= q[1] and q[2] >= q[0], q
    first = int(np.argmax(tone[0] > min_tone))  # the first column with ink
    xs = np.concatenate([_chain_points(s, c)[:, 0] for c in s.chains()])
    assert xs.min() >= first - 0.5
    # a flat tone at or below min_tone draws nothing
    assert len(streamline_hatch(np.full((h, w), min_tone, np.float32), _constant(h, w, 1.0, 0.0))) == 0


def test_determinism_bad_input_and_white():
    h, w = 60, 70
    tone = np.full((h, w), 0.5, np.float32)
    tone[:, :20] = 0.9
    flow = _radial(70)[:h]
    a = streamline_hatch(tone, flow, rng=3)
    b = streamline_hatch(tone, flow, rng=np.random.default_rng(3))
    assert len(a) and np.array_equal(a.control, b.control) and np.array_equal(a.group, b.group)
    white = streamline_hatch(np.zeros((h, w), np.float32), flow)
    assert len(white) == 0 and white.meta["height"] == h and white.meta["width"] == w
    bad = [dict(tone=np.zeros((4, 4, 3), np.float32)), dict(tone=np.zeros((4, 4), np.int64)),
           dict(tone=np.full((h, w), np.nan, np.float32)), dict(flow=np.zeros((h, w, 3), np.float32)),
           dict(flow=np.full((h, w, 2), np.inf, np.float32)), dict(spacing=0.4), dict(spacing=float("nan")),
           dict(families=3), dict(families=0), dict(step=0.0), dict(step=2.5), dict(min_tone=1.0),
           dict(min_length=-1.0), dict(width=0.0), dict(pen=-1.0),
           dict(region=np.ones((h, w), np.uint8)), dict(region=np.ones((h, w + 1), bool))]
    for kw in bad:
        args = dict(tone=tone, flow=flow) | kw
        with pytest.raises(ValueError):
            streamline_hatch(args.pop("tone"), args.pop("flow"), **args)


def test_zero_flow_falls_back_to_45_degrees():
    s = streamline_hatch(np.full((40, 40), 0.5, np.float32), np.zeros((40, 40, 2), np.float32), families=1)
    assert s.n_chains > 3
    d = s.control[:, 2] - s.control[:, 0]
    assert np.allclose(np.abs(d[:, 0]), np.abs(d[:, 1]), atol=1e-3)  # +-45 degrees
    assert np.all(d[:, 0] * d[:, 1] < 0)  # up to the right on screen (y down)


def test_two_families_cross_at_dark_tones():
    h, w = 64, 64
    flow = _constant(h, w, 1.0, 0.0)
    dark = np.full((h, w), 0.9, np.float32)
    one = streamline_hatch(dark, flow, spacing=2.0, families=1)
    two = streamline_hatch(dark, flow, spacing=2.0, families=2)

    def vertical(s):
        d = s.control[:, 2] - s.control[:, 0]
        return np.abs(d[:, 1]) > np.abs(d[:, 0])

    assert not vertical(one).any()
    n1 = two.meta["streamlines"][0]
    assert n1 == one.n_chains and two.meta["streamlines"][1] > 5
    fam2 = np.concatenate(two.chains()[n1:])
    assert vertical(two)[fam2].all() and not vertical(two)[np.concatenate(two.chains()[:n1])].any()
    # below CROSS_TONE the second family is not drawn
    light = streamline_hatch(np.full((h, w), 0.4, np.float32), flow, spacing=2.0, families=2)
    assert light.meta["streamlines"][1] == 0 and not vertical(light).any()


def test_pen_sets_the_spacing_and_the_doc_example_runs():
    tone = np.full((40, 40), 0.8, np.float32)
    s = streamline_hatch(tone, _constant(40, 40, 1.0, 0.0), pen=1.0, families=1)
    assert s.meta["spacing"] == pytest.approx(pen_spacing(1.0, 1))
    assert doctest.testmod(streamlines_module).failed == 0
