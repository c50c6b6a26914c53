"""Pen order: 2-opt and Or-opt to a local optimum, work bounds (no clock), byte-stable results,
the same order with and without numba."""

import json
import subprocess
import sys
from pathlib import Path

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
    c, rep = order_chains(s, max_evals=0)  # a zero budget is a valid bound: the greedy order
    d, rep0 = order_chains(s, two_opt=False)
    assert np.array_equal(c.control, d.control) and rep["evaluations"] == 0
    assert rep["travel_after"] > order_chains(s)[1]["travel_after"]


def _ends(s):
    from vectorize import chain_ends

    _, st, en = chain_ends(s)
    return st.astype(np.float64), en.astype(np.float64)


def test_the_order_is_a_2opt_local_optimum():
    # no reversal of any run i..j (including the first move from the origin) shortens the travel
    out, rep = order_chains(_random_hatch(300, seed=5))
    A, B = _ends(out)  # pen-down and pen-up ends in drawing order
    n = len(A)
    prev = np.vstack([[0.0, 0.0], B[:-1]])
    d = lambda p, q: np.hypot(*(p - q).T)  # noqa: E731
    for i in range(n):
        j = np.arange(i, n)
        nxt = A[np.minimum(j + 1, n - 1)]
        has = j + 1 < n
        old = d(prev[i][None], A[i][None]) + np.where(has, d(B[j], nxt), 0)
        new = d(prev[i][None], B[j]) + np.where(has, d(A[i][None], nxt), 0)
        assert (old - new).max() <= 1e-6, (i, (old - new).max())


_NO_NUMBA = """
import json, sys
sys.modules["numba"] = None  # as in the core-only install
sys.path.insert(0, sys.argv[1])
import numpy as np
from test_pen_order import _random_hatch
from vectorize import _order, order_chains
assert not _order.have_numba()
out, rep = order_chains(_random_hatch(1200, seed=7))
print(json.dumps({"ctrl": out.control.round(4).tolist(), "travel": rep["travel_after"]}))
"""


def test_the_order_is_the_same_without_numba():
    import pytest

    from vectorize import _order

    if not _order.have_numba():
        pytest.skip("numba is not installed: nothing to compare with")
    out, rep = order_chains(_random_hatch(1200, seed=7))  # above 1000 chains: neighbour lists
    res = subprocess.run([sys.executable, "-c", _NO_NUMBA, str(Path(__file__).parent)], capture_output=True,
                         text=True, timeout=300, cwd=str(Path(__file__).parents[2]))
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    assert got["travel"] == rep["travel_after"]
    assert np.array_equal(np.array(got["ctrl"]), out.control.round(4))
