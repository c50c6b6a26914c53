"""The compiled walk of the stroke graph (vectorize._trace_jit) gives the Python walk's edges:
the same pixels in the same order, the same junction labels at their ends, the same loops."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from skimage.morphology import skeletonize  # noqa: E402

from vectorize import _trace, trace_paths  # noqa: E402


def _python(skel):
    return [(np.asarray(p, np.int64).reshape(-1, 2), a, b) for p, a, b in _trace._walk_graph(skel)]


def _compiled(skel, monkeypatch):
    monkeypatch.setattr(_trace, "JIT_FROM", 0)
    return _trace._walk_edges(skel)


def _assert_same(a, b):
    assert len(a) == len(b)
    for (pa, aa, ba), (pb, ab, bb) in zip(a, b):
        assert pa.dtype == pb.dtype and np.array_equal(pa, pb)
        assert (aa, ba) == (ab, bb)


@pytest.mark.parametrize("seed", range(4))
def test_random_masks_and_their_skeletons(seed, monkeypatch):
    """Raw masks give every degree of node and junction clusters; skeletons, the real case."""
    rng = np.random.default_rng(seed)
    for t in range(60):
        h, w = rng.integers(1, 50, 2)
        m = rng.random((h, w)) < rng.uniform(0.05, 0.7)
        skel = skeletonize(m) if t % 2 else m
        _assert_same(_compiled(skel, monkeypatch), _python(skel))


def test_loops_lines_and_crossings(monkeypatch):
    y, x = np.mgrid[0:120, 0:160]
    ink = np.zeros((120, 160), bool)
    ink |= np.abs(np.hypot(y - 40, x - 40) - 25) < 0.8  # a loop without nodes
    ink[90, 10:150] = True  # a line
    ink[60:118, 120] = True  # crossing it
    ink[5:30, 100:130] |= np.eye(25, 30, dtype=bool)  # a diagonal
    skel = skeletonize(ink)
    edges = _compiled(skel, monkeypatch)
    assert any(a == -1 for _, a, _ in edges)  # the loop is there
    _assert_same(edges, _python(skel))


def test_trace_paths_the_same_either_walk(monkeypatch):
    y, x = np.mgrid[0:200, 0:300]
    ink = np.zeros((200, 300), np.float32)
    for k in range(9):
        ink[np.abs(np.hypot(y - 100, x - 40 - 25 * k) - 14 - k % 4) < 1.2] = 1
    monkeypatch.setattr(_trace, "JIT_FROM", 10**12)
    monkeypatch.setitem(__import__("sys").modules, "numba", None)
    slow = trace_paths(ink)
    monkeypatch.undo()
    monkeypatch.setattr(_trace, "JIT_FROM", 0)
    fast = trace_paths(ink)
    assert len(fast) == len(slow) > 5
    for a, b in zip(fast, slow):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.widths, b.widths) and a.closed == b.closed


def test_a_junction_of_hundreds_of_ends_links_as_the_pairwise_loop_does(monkeypatch):
    """A dense skeleton (a shaded drawing traced whole) clusters its junctions into one node
    with hundreds of ends; pairing them by numpy (``_Links._through_big``; its time:
    ``benchmarks/bench_trace_speed.py``) links the same ends as the pair-by-pair loop."""
    import collections

    rng = np.random.default_rng(0)
    ink = (rng.random((150, 150)) < 0.5).astype(np.float32)
    ends = collections.Counter()
    for _, a, b in _trace._walk_edges(skeletonize(ink > 0)):
        ends[a] += a > 0
        ends[b] += b > 0
    assert max(ends.values()) > 4 * _trace._BIG_JUNCTION
    fast = trace_paths(ink)
    monkeypatch.setattr(_trace, "_BIG_JUNCTION", 10**9)
    slow = trace_paths(ink)
    assert len(fast) == len(slow) > 20
    for a, b in zip(fast, slow):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.widths, b.widths)


def test_the_widths_distance_is_scipys_bit_for_bit():
    from scipy import ndimage as ndi

    rng = np.random.default_rng(5)
    for _ in range(60):
        h, w = rng.integers(1, 200, 2)
        m = rng.random((h, w)) < rng.uniform(0.3, 0.999)
        assert np.array_equal(_trace._distance(m), ndi.distance_transform_edt(m))
    far = np.ones((700, 900), bool)
    far[0, 0] = False  # distances up to 1,140 px: SciPy past 1,024
    assert np.array_equal(_trace._distance(far), ndi.distance_transform_edt(far))
    assert np.array_equal(_trace._distance(np.ones((9, 7), bool)), ndi.distance_transform_edt(np.ones((9, 7), bool)))


def test_a_huge_junction_links_near_ends_only(monkeypatch):
    """Past _HUGE_JUNCTION ends, only each end's nearest ends are candidates: every link made
    there joins two ends among each other's nearest."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(0)
    ink = (rng.random((150, 150)) < 0.5).astype(np.float32)
    monkeypatch.setattr(_trace, "_HUGE_JUNCTION", 64)
    monkeypatch.setattr(_trace, "_HUGE_NEIGHBOURS", 4)
    made = []
    real = _trace._Links._through_big

    def spy(self, inc):
        before = dict(self.link)
        real(self, inc)
        made.append((inc, {k: v for k, v in self.link.items() if k not in before}))

    monkeypatch.setattr(_trace._Links, "_through_big", spy)
    paths = trace_paths(ink)
    assert paths
    inc, new = max(made, key=lambda m: len(m[0]))
    assert len(inc) > 64 and new
    paths_e = _trace._prune_spurs(_trace._edge_paths(_trace.binarize(ink)), 6.0)
    where = {e: paths_e[e[0]]["p"][0 if e[1] == 0 else -1] for e in inc}
    ends = np.array([where[e] for e in inc])
    _, nb = cKDTree(ends).query(ends, k=5)
    near = {(inc[a], inc[b]) for a in range(len(inc)) for b in nb[a]}
    for a, b in new.items():
        assert (a, b) in near or (b, a) in near
