"""The fit's per-path preparation done for every path at once (``_prepare_all``, and the
segment deviation ``_curve_deviation``) gives the bits of the per-path reference."""

import numpy as np
import pytest

from vectorize import FitParams, TracedPath
from vectorize import _fit


def _paths(rng, count):
    out = []
    for _ in range(count):
        kind = rng.integers(0, 5)
        k = int(rng.integers(0, 60))
        if kind == 0:  # a closed loop: its last point repeats the first
            a = np.linspace(0, 2 * np.pi, max(k, 3))
            pts = np.stack([30 * np.cos(a), 20 * np.sin(a)], 1) + rng.normal(0, 0.4, (len(a), 2))
            pts[-1] = pts[0]
        elif kind == 1:  # a zigzag with corners
            pts = np.cumsum(rng.choice([-3.0, 3.0], (k, 2)) * [1, 0.2], 0)
            pts[:, 1] += np.repeat(np.arange((k + 7) // 8) % 2 * 15.0, 8)[:k]
        elif kind == 2:  # repeated points (removed as duplicates)
            pts = np.repeat(rng.normal(0, 10, (max(k // 3, 1), 2)), 3, 0)
        else:  # a pixel staircase
            pts = np.cumsum(rng.integers(0, 2, (k, 2)), 0).astype(float)
        out.append(TracedPath(pts.astype(np.float32), rng.uniform(1, 4, len(pts)).astype(np.float32)))
    return out


@pytest.mark.parametrize("smooth", [1.5, 0.0, 0.1, 4.0])
def test_prepare_all_matches_per_path(smooth):
    rng = np.random.default_rng(int(smooth * 10))
    params = FitParams(smooth=smooth, corner_angle=50.0)
    for _ in range(8):
        paths = _paths(rng, int(rng.integers(1, 30)))
        ref = [(_fit._prepare(p, params), g) for g, p in enumerate(paths)]
        ref = [(r, g) for r, g in ref if r is not None]
        got = _fit._prepare_all(paths, params)
        if not ref:
            assert got is None or len(got[3]) == 0
            continue
        P, W, off, n, which, corner = got
        assert which.tolist() == [g for _, g in ref]
        for (pts, widths, cuts), o, m, cs in zip((r for r, _ in ref), off, n, corner):
            assert np.array_equal(P[o:o + m], pts)
            assert np.array_equal(W[o:o + m], widths)
            assert [0] + cs + [m - 1] == cuts


def test_prepare_all_found_corners():
    """The zigzags have corners, so the flat corner search is exercised, not only skipped."""
    rng = np.random.default_rng(3)
    paths = [p for p in _paths(rng, 60) if len(p.points) > 30]
    corner = _fit._prepare_all(paths, FitParams())[5]
    assert sum(len(c) for c in corner) > 5


def test_curve_deviation_matches_loop():
    from vectorize import bezier

    rng = np.random.default_rng(0)
    for _ in range(20):
        m = int(rng.integers(1, 30))
        ctrl = rng.normal(size=(m, 3, 2)) * 20
        plists = [rng.normal(size=(int(rng.integers(1, 25)), 2)) * 20 for _ in range(m)]
        t = np.linspace(0.0, 1.0, 17)
        ref = []
        for c, pp in zip(ctrl, plists):
            q = bezier.evaluate(np.broadcast_to(c, (17, 3, 2)), t)
            ref.append(np.sqrt(((q[:, None, :] - pp[None]) ** 2).sum(-1).min(1).max()))
        assert np.array_equal(_fit._curve_deviation(ctrl, plists), np.array(ref))
    assert _fit._curve_deviation(np.zeros((0, 3, 2)), []).shape == (0,)
