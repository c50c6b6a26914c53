"""Pen order: Or-opt after 2-opt, work bounds (no clock), byte-stable results."""

import numpy as np

from vectorize import StrokeSet, order_chains, pen_travel


def _segments(pts):
    """One straight chain per (p0, p1) pair."""
    pts = np.asarray(pts, np.float32)
    ctrl = np.stack([pts[:, 0], pts.mean(1), pts[:, 1]], 1)
    return StrokeSet(ctrl, np.full((len(ctrl), 2), 0.5, np.float32), group=np.arange(len(ctrl)))


def _random_hatch(n=600, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.uniform(0, 300, n)
    x0 = rng.uniform(0, 300, n)
    return _segments(np.stack([np.stack([x0, y], 1), np.stack([x0 + rng.uniform(3, 30, n), y], 1)], 1))


def test_or_opt_shortens_and_never_lengthens():
    s = _random_hatch()
    with_or, rep = order_chains(s)
    without, rep0 = order_chains(s, or_opt=False)
    assert rep["travel_after"] <= rep0["travel_after"] + 1e-6
    assert rep["travel_after"] < rep["travel_before"]
    assert abs(rep["travel_after"] - pen_travel(with_or)) < 1e-3
    # every chain kept exactly once (as is or reversed)
    key = lambda c: tuple(sorted(map(tuple, np.round(c[[0, 2]], 3))))  # noqa: E731
    assert sorted(map(key, with_or.control)) == sorted(map(key, s.control))


def test_or_opt_moves_a_straggler():
    # a row of short segments left to right with one of them far out of place at the end
    row = [[[10 * i, 0], [10 * i + 5, 0]] for i in range(20)]
    s = _segments(row[:10] + row[11:] + [row[10]])
    _, rep = order_chains(s, two_opt=True)
    assert rep["travel_after"] <= 19 * 5 + 1e-3


def test_pen_order_is_deterministic_and_bounded():
    s = _random_hatch(400, seed=3)
    a, _ = order_chains(s)
    b, _ = order_chains(s)
    assert np.array_equal(a.control, b.control)
    c, rep = order_chains(s, or_evals=0)  # a zero budget is a valid bound: no Or-opt move
    d, rep0 = order_chains(s, or_opt=False)
    assert np.array_equal(c.control, d.control)
