"""Tone as stipples: weighted Voronoi stippling (Secord 2002), the single-line TSP variant, and
the two measures (tone error, pen-up travel)."""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from vectorize import StrokeSet
from vectorize._stipple import (DOT_LENGTH, HEX, PEN_STIPPLE_DARKEST, pen_up_travel, stipple, stipple_points,
                                stipple_tone_error, tsp_order)


def _ramp(h=64, w=256, white=32):
    """Ink 0 in the first ``white`` columns, then rising linearly to 1 at the right edge."""
    x = np.arange(w, dtype=np.float32)
    row = np.clip((x - white) / (w - 1 - white), 0, 1)
    return np.tile(row, (h, 1)).astype(np.float32)


def _blob(h=80, w=120):
    """A dark soft disc in the upper left on a light grey."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    return (0.1 + 0.85 * np.exp(-((x - 35) ** 2 + (y - 30) ** 2) / (2 * 15.0 ** 2))).astype(np.float32)


def _nn_cv(p):
    d, _ = cKDTree(p).query(p, 2)
    return float(d[:, 1].std() / d[:, 1].mean())


def _length(p):
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def test_dot_density_follows_the_ramp_and_white_gets_none():
    tone = _ramp()
    p = stipple_points(tone, spacing=2.5)
    assert abs(len(p) - tone.sum() / (HEX * 2.5 ** 2)) <= 0.01 * len(p) + 1  # the dot-count law
    edges = np.linspace(32, 256, 5)
    counts = np.histogram(p[:, 0], bins=edges)[0]
    assert np.all(np.diff(counts) > 0), counts
    assert counts[-1] >= 4 * counts[0], counts  # expected ratio 7 (mean tones 1/8 and 7/8)
    # no dot where the tone is 0 (the white strip, and the ramp's zero column x in [32, 33))
    assert p[:, 0].min() >= 33.0
    assert np.all(tone[p[:, 1].astype(int), p[:, 0].astype(int)] > 0)
    assert p[:, 1].min() >= 0 and p[:, 1].max() <= 64 and p[:, 0].max() <= 256


def test_lloyd_relaxation_spreads_the_dots_evenly():
    tone = np.full((96, 96), 0.5, np.float32)
    start = stipple_points(tone, spacing=3.0, iterations=0, rng=5)
    relaxed = stipple_points(tone, spacing=3.0, iterations=20, rng=5)
    assert len(start) == len(relaxed) == round(96 * 96 * 0.5 / (HEX * 9))
    cv0, cv1 = _nn_cv(start), _nn_cv(relaxed)
    assert cv1 < 0.5 * cv0, (cv0, cv1)
    # and the dots end up about the spacing of the law apart (3 / sqrt(0.5) for this tone)
    d, _ = cKDTree(relaxed).query(relaxed, 2)
    assert 0.75 * 3 / math.sqrt(0.5) < np.median(d[:, 1]) < 1.1 * 3 / math.sqrt(0.5)


@pytest.mark.parametrize("n", [300, 1500])  # every 2-opt pair below 1 000 points, neighbour lists above
def test_tsp_order_is_a_permutation_and_2opt_never_lengthens(n):
    p = np.random.default_rng(n).uniform(0, 400, (n, 2))
    nn = tsp_order(p, two_opt=False)
    best = tsp_order(p)
    only2 = tsp_order(p, or_opt=False)
    for o in (nn, best, only2):
        assert o.dtype == np.int64 and sorted(o.tolist()) == list(range(n))
    assert _length(p[best]) <= _length(p[nn]) + 1e-6
    assert _length(p[only2]) <= _length(p[nn]) + 1e-6
    assert _length(p[best]) < 0.95 * _length(p[nn])  # on random points it clearly helps
    assert np.array_equal(best, tsp_order(p))  # deterministic
    assert tsp_order(np.zeros((0, 2))).tolist() == [] and tsp_order([[1.0, 2.0]]).tolist() == [0]


def test_single_line_visits_every_dot_once_in_one_continuous_chain():
    tone = _blob()
    pts = stipple_points(tone, spacing=3.0, rng=2)
    s = stipple(tone, spacing=3.0, rng=2, tsp=True)
    assert s.n_chains == 1 and len(s) == len(pts) - 1 == s.meta["dots"] - 1
    assert set(s.layer.tolist()) == {3}
    c = s.control
    assert np.array_equal(c[1:, 0], c[:-1, 2])  # continuous: each P0 is the previous P2
    assert np.allclose(c[:, 1], 0.5 * (c[:, 0] + c[:, 2]), atol=1e-4)  # straight
    verts = np.concatenate([c[:1, 0], c[:, 2]])
    key = lambda a: sorted(map(tuple, np.round(a, 3)))  # noqa: E731
    assert key(verts) == key(pts.astype(np.float32))  # every dot exactly once
    assert len(np.unique(np.round(verts, 3), axis=0)) == len(pts)
    assert abs(s.meta["path_length"] - float(s.lengths(2).sum())) < 0.01 * s.meta["path_length"]
    assert s.meta["path_length"] <= s.meta["nn_length"] + 1e-6
    assert pen_up_travel(s) == 0.0


def test_dots_are_short_strokes_on_the_tone_layer():
    tone = _blob()
    s = stipple(tone, spacing=3.0, dot_size=1.2)
    assert len(s) == s.meta["dots"] == s.n_chains > 100
    assert np.array_equal(s.group, np.arange(len(s)))  # each dot its own chain
    assert set(s.layer.tolist()) == {3}
    assert (s.meta["height"], s.meta["width"]) == tone.shape and s.meta["spacing"] == 3.0
    seg = np.linalg.norm(s.control[:, 2] - s.control[:, 0], axis=1)
    assert np.allclose(seg, DOT_LENGTH * 1.2, atol=1e-4)  # short but not zero-length
    assert np.allclose(s.control[:, 1], 0.5 * (s.control[:, 0] + s.control[:, 2]), atol=1e-4)
    assert np.allclose(s.radius, 0.6)
    mid = s.control[:, 1].astype(float)
    assert key_set(mid) == key_set(stipple_points(tone, spacing=3.0))  # centred on the dots
    # the chains come in a pen order far better than a random one
    shuffled = s.subset(np.random.default_rng(0).permutation(len(s)))
    shuffled.group = np.arange(len(s))
    assert pen_up_travel(s) < 0.2 * pen_up_travel(shuffled)


def key_set(a):
    return sorted(map(tuple, np.round(np.asarray(a, np.float32), 3)))


def test_pen_sets_radius_and_the_dot_count():
    tone = np.ones((60, 60), np.float32)
    pen = 0.8
    s = stipple(tone, pen=pen)
    assert np.allclose(s.radius, pen / 2)
    # the darkest tone gets PEN_STIPPLE_DARKEST of ink coverage by the law
    area = math.pi * (pen / 2) ** 2 + pen * DOT_LENGTH * 1.0
    assert abs(len(s) * area / tone.size - PEN_STIPPLE_DARKEST) < 0.02
    assert len(stipple(tone, pen=pen, spacing=4.0)) < len(s)  # an explicit spacing wins


def test_determinism_white_tone_and_n_dots():
    tone = _blob()
    a, b = stipple(tone, n_dots=200, rng=7), stipple(tone, n_dots=200, rng=7)
    assert np.array_equal(a.control, b.control) and len(a) == 200
    c = stipple(tone, n_dots=200, rng=np.random.default_rng(8))
    assert not np.array_equal(a.control, c.control)
    for t in (np.zeros((30, 40), np.float32),):
        for tsp in (False, True):
            e = stipple(t, tsp=tsp)
            assert len(e) == 0 and isinstance(e, StrokeSet)
            assert (e.meta["height"], e.meta["width"], e.meta["dots"]) == (30, 40, 0)
        assert stipple_points(t, n_dots=50).shape == (0, 2)
    assert len(stipple(tone, n_dots=0)) == 0
    assert len(stipple(tone, n_dots=1, tsp=True)) == 1  # one dot: a dot, not a path


def test_bad_inputs_raise_value_errors():
    t = np.full((20, 20), 0.5, np.float32)
    bad = [
        (lambda: stipple(np.zeros((4, 4, 3), np.float32)), "tone"),
        (lambda: stipple(np.full((4, 4), np.nan, np.float32)), "NaN"),
        (lambda: stipple(np.full((4, 4), 1.5, np.float32)), r"\[0, 1\]"),
        (lambda: stipple(np.zeros((4, 4), np.uint8)), "float"),
        (lambda: stipple(t, n_dots=-1), "n_dots"),
        (lambda: stipple(t, n_dots=2.5), "n_dots"),
        (lambda: stipple(t, n_dots=10, spacing=3.0), "not both"),
        (lambda: stipple(t, spacing=0), "spacing"),
        (lambda: stipple(t, iterations=201), "iterations"),
        (lambda: stipple(t, iterations=-1), "iterations"),
        (lambda: stipple(t, dot_size=0), "dot_size"),
        (lambda: stipple(t, pen=-1.0), "pen"),
        (lambda: stipple(t, tsp="yes"), "tsp"),
        (lambda: stipple(t, rng=-3), "rng"),
        (lambda: stipple_points(t, spacing=0.5, max_dots=100), "max_dots"),
        (lambda: tsp_order(np.zeros((5, 3))), "points"),
        (lambda: tsp_order([[0.0, np.inf]]), "points"),
        (lambda: tsp_order(np.zeros((5, 2)), max_passes=0), "max_passes"),
        (lambda: stipple_tone_error(stipple(t), t, blur=0), "blur"),
        (lambda: stipple_tone_error("x", t), "StrokeSet"),
        (lambda: pen_up_travel(None), "StrokeSet"),
    ]
    for f, match in bad:
        with pytest.raises(ValueError, match=match):
            f()


def test_tone_error_prefers_the_stippling_of_the_tone_itself():
    tone = _blob()
    own = stipple(tone, spacing=2.5, rng=1)
    flipped = stipple(np.ascontiguousarray(tone[::-1, ::-1]), spacing=2.5, rng=1)
    random = stipple(tone, spacing=2.5, rng=1, iterations=0)
    e_own, e_flip, e_rand = (stipple_tone_error(s, tone) for s in (own, flipped, random))
    assert e_own < 0.5 * e_flip, (e_own, e_flip)
    assert e_own < e_rand, (e_own, e_rand)  # relaxed dots follow the tone more smoothly
    # the single line carries the same ink distribution, roughly
    line = stipple(tone, spacing=2.5, rng=1, tsp=True)
    assert stipple_tone_error(line, tone) < e_flip
    # a blur twice as wide smooths the dot noise away
    assert stipple_tone_error(own, tone, blur=2 * own.meta["spacing"]) < e_own


def test_pen_up_travel_of_a_hand_made_set():
    ctrl = np.array([[[0, 0], [1, 0], [2, 0]],     # chain 0 ends at (2, 0)
                     [[5, 4], [5, 5], [5, 6]],     # chain 1 starts 5 px away
                     [[5, 6], [6, 6], [7, 6]],     # still chain 1 (no pen-up)
                     [[7, 9], [7, 10], [7, 11]]], np.float32)  # chain 2 starts 3 px away
    s = StrokeSet(ctrl, group=[0, 1, 1, 2])
    assert pen_up_travel(s) == pytest.approx(8.0)
    assert pen_up_travel(s.subset([0])) == 0.0 and pen_up_travel(StrokeSet.empty()) == 0.0


def test_dots_and_the_single_line_reach_the_svg():
    from vectorize import to_svg

    t = np.zeros((60, 80), np.float32)
    t[10:50, 10:70] = 0.6
    dots, line = stipple(t, spacing=3.0), stipple(t, spacing=3.0, tsp=True)
    assert to_svg(dots, 80, 60)[0].count("<path") == len(dots) > 100  # no dot dropped
    assert to_svg(line, 80, 60)[0].count("<path") == 1


@pytest.mark.parametrize("level", (0.45, 0.7))
def test_pen_stipples_ink_the_paper_about_as_dark_as_the_tone(render, level):
    """Rendered with a real renderer, the dots of a pen cover between 3/4 of a flat tone and
    the tone (measured 0.81-0.84 of it; at 60% of the darkest coverage, before 2026-12-25,
    0.58-0.60: every tone drawn far too light). One line through the stipples (``tsp``) draws
    its own ink between the dots, so it takes fewer of them."""
    from vectorize import to_svg

    tone = np.full((120, 120), level, np.float32)
    inner = (slice(20, -20), slice(20, -20))
    dots = stipple(tone, pen=2.0, iterations=10)
    ink = render(to_svg(dots, 120, 120, width_mode="pen", pen_width_mm=2.0 * 25.4 / 96)[0], 120, 120)
    assert 0.75 * level <= float(ink[inner].mean()) <= level + 0.05
    assert stipple(tone, pen=2.0, iterations=10, tsp=True).meta["dots"] < dots.meta["dots"]
