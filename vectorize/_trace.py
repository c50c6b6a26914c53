"""Centerline tracing: ink map -> skeleton -> stroke graph -> polylines with widths."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage as ndi

__all__ = ["binarize", "trace_paths", "TracedPath"]

_NB = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def _same(a, b) -> bool:
    """Two 2-D points equal to 1e-6 px (np.allclose is slow on tiny arrays)."""
    return abs(float(a[0]) - float(b[0])) + abs(float(a[1]) - float(b[1])) < 1e-6


@dataclass
class TracedPath:
    """One traced centerline: points (K, 2) as (x, y) pixel centres and widths (K,) in pixels."""

    points: np.ndarray
    widths: np.ndarray
    closed: bool = False

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum()) if len(self.points) > 1 else 0.0


def binarize(ink: np.ndarray, *, threshold: float | str = "otsu", min_area: int = 4) -> np.ndarray:
    """Ink map (float, 1 = ink) -> boolean mask.

    ``threshold="otsu"`` picks Otsu's threshold on the inked pixels, never below 0.25 and never
    above 0.6 (a soft line drawing is bimodal, but a blank page is not); a number in (0, 1) is
    used as is. Connected specks smaller than ``min_area`` pixels are dropped.
    """
    from skimage.filters import threshold_otsu

    a = np.asarray(ink, dtype=np.float32)
    if a.ndim != 2:
        raise ValueError(f"ink must have shape (H, W), got {a.shape}")
    if isinstance(threshold, str):
        if threshold != "otsu":
            raise ValueError(f"threshold must be 'otsu' or a number in (0, 1), got {threshold!r}")
        vals = a[a > 0.05]
        th = 0.5
        if vals.size > 16 and np.ptp(vals) > 1e-3:
            th = float(np.clip(threshold_otsu(vals), 0.25, 0.6))
    else:
        th = float(threshold)
        if not 0 < th < 1:
            raise ValueError(f"threshold must be in (0, 1), got {threshold!r}")
    mask = a >= th
    if min_area > 1 and mask.any():
        lab, n = ndi.label(mask, structure=np.ones((3, 3)))
        sizes = np.bincount(lab.ravel())
        keep = sizes >= min_area
        keep[0] = False
        mask = keep[lab]
    return mask


def _neighbors(skel):
    k = np.ones((3, 3), np.int32)
    k[1, 1] = 0
    return ndi.convolve(skel.astype(np.int32), k, mode="constant") * skel


def _graph(skel):
    """(the skeleton padded by one pixel, its nodes: end points and junctions, the nodes'
    8-connected cluster labels), each (H + 2, W + 2)."""
    h, w = skel.shape
    pad = np.zeros((h + 2, w + 2), bool)
    pad[1:-1, 1:-1] = skel
    node_m = pad & (_neighbors(pad) != 2)
    jl_img, _ = ndi.label(node_m, structure=np.ones((3, 3)))
    return pad, node_m, jl_img


#: skeletons of at least this many pixels are walked by the compiled walk
#: (:mod:`vectorize._trace_jit`) where numba is installed; smaller ones too once numba is imported
JIT_FROM = 20_000


def _walk_edges(skel) -> list[tuple[np.ndarray, int, int]]:
    """:func:`_walk_graph`'s edges as (K, 2) int64 (row, column) arrays, compiled for a large
    skeleton (the same edges)."""
    import sys

    from ._order import have_numba

    if sys.modules.get("numba") is None and (int(np.count_nonzero(skel)) < JIT_FROM or not have_numba()):
        return [(np.asarray(pix, dtype=np.int64).reshape(-1, 2), a, b) for pix, a, b in _walk_graph(skel)]
    from ._trace_jit import walk_flat

    pad, node_m, jl_img = _graph(skel)
    W = pad.shape[1]
    pix, starts, ea, eb = walk_flat(pad, node_m, jl_img)
    rc = np.stack([pix // W - 1, pix % W - 1], axis=1)
    return [(rc[starts[i]: starts[i + 1]], int(ea[i]), int(eb[i])) for i in range(len(ea))]


def _walk_graph(skel):
    """Split a skeleton into edges between nodes (end points / junctions) and loose loops.

    Works on flat indices of the skeleton padded by one pixel (no bounds checks) with
    Python sets and lists, which is several times faster than numpy scalar indexing.
    """
    pad, node_m, jl_img = _graph(skel)
    W = pad.shape[1]
    flat = np.flatnonzero(pad)
    on = set(flat.tolist())
    node_flat = np.flatnonzero(node_m)
    node = set(node_flat.tolist())
    jl = dict(zip(node_flat.tolist(), jl_img.ravel()[node_flat].tolist()))
    offs = [dr * W + dc for dr, dc in _NB]
    nb = {p: [p + o for o in offs if p + o in on] for p in flat.tolist()}
    visited: set = set()  # visited non-node pixels
    used_steps = set()
    edges = []  # (list of (r, c), start node label, end node label)

    def rc(path):
        return [(p // W - 1, p % W - 1) for p in path]

    for p0 in node_flat.tolist():
        for p1 in nb[p0]:
            if (p0, p1) in used_steps:
                continue
            if p1 in node:
                if jl[p1] == jl[p0]:
                    continue  # inside one junction cluster
                used_steps.add((p0, p1))
                used_steps.add((p1, p0))
                edges.append((rc([p0, p1]), jl[p0], jl[p1]))
                continue
            if p1 in visited:
                continue
            path = [p0, p1]
            visited.add(p1)
            prev, cur = p0, p1
            end_label = 0
            while True:
                nxt = None
                recent = path[-3:]
                for q in nb[cur]:
                    if q == prev or q in recent:
                        continue
                    if q in node:
                        if nxt is None or nxt not in node:
                            nxt = q
                        continue
                    if q not in visited and nxt is None:
                        nxt = q
                if nxt is None:
                    break
                path.append(nxt)
                if nxt in node:
                    end_label = jl[nxt]
                    used_steps.add((nxt, cur))
                    break
                visited.add(nxt)
                prev, cur = cur, nxt
            used_steps.add((p0, p1))
            edges.append((rc(path), jl[p0], end_label))
    # loops without nodes (closed curves)
    rest = on - node - visited
    for start in sorted(rest):
        if start not in rest:
            continue
        path = [start]
        rest.discard(start)
        cur = start
        while True:
            nxt = next((q for q in nb[cur] if q in rest), None)
            if nxt is None:
                break
            rest.discard(nxt)
            path.append(nxt)
            cur = nxt
        if len(path) > 2:
            path.append(path[0])
        edges.append((rc(path), -1, -1))
    return edges


def _tangent(pts, at_start: bool, n: int = 6):
    seg = pts[: n + 1] if at_start else pts[::-1][: n + 1]
    v = seg[-1] - seg[0]
    nv = np.linalg.norm(v)
    return v / nv if nv > 0 else v


def trace_paths(
    ink: np.ndarray,
    *,
    threshold: float | str = "otsu",
    min_length: float = 8.0,
    spur_length: float = 6.0,
    gap: float = 4.0,
    join_angle: float = 40.0,
) -> list[TracedPath]:
    """Trace the centerlines of a line drawing.

    Binarize (:func:`binarize`), skeletonize (scikit-image, Zhang's method), build the
    stroke graph (end points and junction clusters), split it into edges, prune spurs
    (edges from a junction to an end point shorter than ``spur_length``), continue a path
    through each junction along the best-aligned tangent (if the turn is below
    ``join_angle`` degrees) so that crossing lines stay whole, and bridge gaps of at most
    ``gap`` pixels between aligned end points. Widths come from the distance transform of
    the mask (2 d - 1 for the distance d from a skeleton pixel to the nearest paper pixel).

    Args:
        ink: float32 (H, W) ink map in [0, 1] (1 = ink).
        threshold: binarization threshold (see :func:`binarize`).
        min_length: drop paths shorter than this (pixels) after joining.
        spur_length: prune dangling branches shorter than this.
        gap: bridge end points closer than this (pixels) whose tangents agree.
        join_angle: maximum turn (degrees) for continuing through a junction or a gap.

    Returns:
        list of :class:`TracedPath` with (x, y) points at pixel centres.
    """
    for name, v in (("min_length", min_length), ("spur_length", spur_length), ("gap", gap)):
        if not np.isfinite(v) or v < 0:
            raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
    if not 0 <= join_angle <= 180:
        raise ValueError(f"join_angle must be in [0, 180], got {join_angle!r}")
    mask = binarize(ink, threshold=threshold)
    if not mask.any():
        return []
    paths = _prune_spurs(_edge_paths(mask), spur_length)
    links = _Links(paths, join_angle)
    links.through_junctions()
    if gap > 0 and len(paths) > 1:
        links.across_gaps(gap)
    out = []
    for e in _assemble_chains(paths, links.link):
        tp = TracedPath(e["p"].astype(np.float32), np.maximum(e["w"], 1.0).astype(np.float32),
                        closed=bool(len(e["p"]) > 2 and _same(e["p"][0], e["p"][-1])))
        if tp.length >= min_length:
            out.append(tp)
    out.sort(key=lambda t: -t.length)
    return out


def _edge_paths(mask) -> list[dict]:
    """The stroke graph's edges of a mask as dicts: points ``p`` (K, 2) at pixel centres,
    widths ``w`` (K,) (2 d - 1 from the distance transform), and the junction labels ``a``,
    ``b`` of their ends (0: a free end, -1: a loop)."""
    from skimage.morphology import skeletonize

    dist = _distance(mask)
    paths = []
    for rc, a, b in _walk_edges(skeletonize(mask)):
        wd = 2.0 * dist[rc[:, 0], rc[:, 1]].astype(np.float64) - 1.0
        paths.append({"p": rc[:, ::-1] + 0.5, "w": wd, "a": int(a), "b": int(b)})
    return paths


def _distance(mask) -> np.ndarray:
    """``scipy.ndimage.distance_transform_edt(mask)``'s values from OpenCV's exact Euclidean
    transform (Felzenszwalb's, 3x faster): its float32 distances squared round to the
    integer squared distances (up to 1,024 px; SciPy beyond), whose float64 roots are SciPy's
    bits."""
    if mask.all():  # no paper: SciPy's own answer
        return ndi.distance_transform_edt(mask)
    import cv2

    d = cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)
    if d.max() > 1024:  # float32's squares no longer sure to round to the right integer
        return ndi.distance_transform_edt(mask)
    return np.sqrt(np.rint(d * d))


def _seg_len(e) -> float:
    return float(np.linalg.norm(np.diff(e["p"], axis=0), axis=1).sum()) if len(e["p"]) > 1 else 0.0


def _prune_spurs(paths, spur_length) -> list[dict]:
    """Drop spurs: edges shorter than ``spur_length`` with one free end (an end point or a
    degree-1 node) and the other at a junction (degree >= 3)."""
    deg: dict[int, int] = {}  # degree of junction labels
    for e in paths:
        for k in (e["a"], e["b"]):
            if k > 0:
                deg[k] = deg.get(k, 0) + 1
    pruned = []
    for e in paths:
        ends = [e["a"], e["b"]]
        free = [k == 0 or deg.get(k, 0) == 1 for k in ends]
        at_junction = [k > 0 and deg.get(k, 0) >= 3 for k in ends]
        if any(free) and any(at_junction) and _seg_len(e) < spur_length:
            for k in ends:
                if k > 0:
                    deg[k] -= 1
            continue
        pruned.append(e)
    return pruned


#: junctions with more ends than this are matched by :meth:`_Links._through_big`
_BIG_JUNCTION = 32
#: past this many ends a junction's candidate pairs are each end with its
#: ``_HUGE_NEIGHBOURS`` nearest ends (by position)
_HUGE_JUNCTION = 4096
_HUGE_NEIGHBOURS = 32


class _Links:
    """Links between path ends: ``link[(path, side)] = (path, side)``, side 0 = start, 1 = end.

    1) continuation through junctions: at each node, pair the incident edges whose tangents
    line up best (a crossing of two lines gives two pairs); 2) gap bridging: free ends closer
    than ``gap`` whose directions agree. Each end is used once and a union-find keeps chains
    acyclic.
    """

    def __init__(self, paths, join_angle):
        self.paths = paths
        self.cos_lim = np.cos(np.deg2rad(join_angle))
        self.parent = list(range(len(paths)))
        self.link: dict[tuple[int, int], tuple[int, int]] = {}
        self._dirs: dict[tuple[int, int], np.ndarray] = {}

    def _find(self, x):
        parent = self.parent
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def end_dir(self, i, side):
        """Unit direction pointing out of path i at that end (computed once per end: the
        paths do not change while they are linked)."""
        d = self._dirs.get((i, side))
        if d is None:
            d = self._dirs[(i, side)] = -_tangent(self.paths[i]["p"], side == 0)
        return d

    def _try(self, i, si, j, sj, cos_val):
        if (i, si) in self.link or (j, sj) in self.link or i == j:
            return False
        if cos_val < self.cos_lim:
            return False
        ri, rj = self._find(i), self._find(j)
        if ri == rj:
            return False
        self.parent[ri] = rj
        self.link[(i, si)] = (j, sj)
        self.link[(j, sj)] = (i, si)
        return True

    def through_junctions(self):
        incident: dict[int, list[tuple[int, int]]] = {}
        for i, e in enumerate(self.paths):
            if len(e["p"]) < 2:
                continue
            if e["a"] > 0:
                incident.setdefault(e["a"], []).append((i, 0))
            if e["b"] > 0:
                incident.setdefault(e["b"], []).append((i, 1))
        for inc in incident.values():
            if len(inc) < 2:
                continue
            if len(inc) > _BIG_JUNCTION:
                self._through_big(inc)
                continue
            cands = []
            for x in range(len(inc)):
                for y in range(x + 1, len(inc)):
                    (i, si), (j, sj) = inc[x], inc[y]
                    # leaving i through the node and entering j: out_i and -out_j agree
                    c = float(self.end_dir(i, si) @ -self.end_dir(j, sj))
                    cands.append((-c, i, si, j, sj))
            for negc, i, si, j, sj in sorted(cands):
                self._try(i, si, j, sj, -negc)

    def _through_big(self, inc):
        """:meth:`through_junctions` at a junction of many ends (a dense skeleton's cluster:
        thousands of ends, millions of pairs): the same greedy matching over the pairs that
        can link (turn below ``join_angle``), ranked by numpy in blocks of rows, in seconds
        rather than minutes. The cosines are numpy's elementwise products, which may differ
        from the small junctions' dot products in the last bit. Past :data:`_HUGE_JUNCTION`
        ends only the :data:`_HUGE_NEIGHBOURS` nearest ends of each end are candidates (all
        pairs would be quadratic in memory and time)."""
        d = np.array([self.end_dir(i, si) for i, si in inc], dtype=np.float64)
        ii, ss = np.array([e[0] for e in inc]), np.array([e[1] for e in inc])
        if len(inc) > _HUGE_JUNCTION:
            from scipy.spatial import cKDTree

            ends = np.array([self.paths[i]["p"][0 if si == 0 else -1] for i, si in inc])
            _, nb = cKDTree(ends).query(ends, k=min(_HUGE_NEIGHBOURS + 1, len(inc)))
            x = np.repeat(np.arange(len(inc)), nb.shape[1])
            y = nb.ravel()
            x, y = np.minimum(x, y), np.maximum(x, y)
            pairs = np.unique(x[x < y] * len(inc) + y[x < y])
            x, y = pairs // len(inc), pairs % len(inc)
            cv = -(d[x, 0] * d[y, 0] + d[x, 1] * d[y, 1])
            ok = cv >= self.cos_lim
            x, y, cv = x[ok], y[ok], cv[ok]
        else:
            xs, ys, cs = [], [], []
            for r0 in range(0, len(inc), 512):  # (512, k) cosines at a time
                r1 = min(len(inc), r0 + 512)
                c = -(d[r0:r1, None, 0] * d[None, :, 0] + d[r0:r1, None, 1] * d[None, :, 1])
                bx, by = np.nonzero((c >= self.cos_lim) & (np.arange(len(inc))[None, :] > np.arange(r0, r1)[:, None]))
                xs.append(bx + r0)
                ys.append(by)
                cs.append(c[bx, by])
            x, y, cv = np.concatenate(xs), np.concatenate(ys), np.concatenate(cs)
        if not len(x):
            return
        order = np.lexsort((ss[y], ii[y], ss[x], ii[x], -cv))
        x, y, cv = x[order], y[order], cv[order]
        link, free = self.link, len(inc)
        for i, si, j, sj, cos in zip(ii[x].tolist(), ss[x].tolist(), ii[y].tolist(), ss[y].tolist(), cv.tolist()):
            if (i, si) in link or (j, sj) in link:
                continue  # what _try checks first, without the call
            if self._try(i, si, j, sj, cos):
                free -= 2
                if free < 2:
                    break

    def across_gaps(self, gap):
        from scipy.spatial import cKDTree

        ends, keys = [], []
        for i, e in enumerate(self.paths):
            if len(e["p"]) < 2:
                continue
            for side in (0, 1):
                if (i, side) not in self.link:
                    ends.append(e["p"][0] if side == 0 else e["p"][-1])
                    keys.append((i, side))
        if len(ends) <= 1:
            return
        pts_e = np.asarray(ends)
        cands = []
        for x, y in cKDTree(pts_e).query_pairs(gap):
            (i, si), (j, sj) = keys[x], keys[y]
            if i == j:
                continue
            dvec = pts_e[y] - pts_e[x]
            dd = float(np.linalg.norm(dvec))
            oi, oj = self.end_dir(i, si), self.end_dir(j, sj)
            c = float(oi @ -oj)
            if dd > 0:  # the bridge itself must also go roughly the same way
                c = min(c, float(oi @ (dvec / dd)) if dd > 1.0 else c)
            cands.append((dd, -c, i, si, j, sj))
        for dd, negc, i, si, j, sj in sorted(cands):
            self._try(i, si, j, sj, -negc)


def _assemble_chains(paths, link) -> list[dict]:
    """Chains of paths following the links: from every unlinked start, then every unlinked
    end, then what is left (loops of links); empty chains dropped."""
    n = len(paths)
    used = [False] * n

    def walk(i, first_side):
        pts, wds = [], []
        cur, side_in = i, first_side
        while cur is not None and not used[cur]:
            used[cur] = True
            e = paths[cur]
            pp, ww = (e["p"], e["w"]) if side_in == 0 else (e["p"][::-1], e["w"][::-1])
            if pts and _same(pts[-1][-1], pp[0]):
                pp, ww = pp[1:], ww[1:]
            pts.append(pp)
            wds.append(ww)
            nxt = link.get((cur, 1 - side_in))
            cur, side_in = (nxt if nxt is not None else (None, 0))
        return {"p": np.concatenate(pts), "w": np.concatenate(wds)}

    chains = []
    for i in range(n):
        if not used[i] and (i, 0) not in link:
            chains.append(walk(i, 0))
    for i in range(n):
        if not used[i] and (i, 1) not in link:
            chains.append(walk(i, 1))
    for i in range(n):
        if not used[i]:
            chains.append(walk(i, 0))
    return [c for c in chains if len(c["p"])]
