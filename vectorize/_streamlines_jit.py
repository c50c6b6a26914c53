"""The streamline tracer of :func:`vectorize.streamline_hatch` compiled by numba: Jobard &
Lefer's loop (:func:`trace_family`) over flat arrays, the same arithmetic, in the same order,
as the pure-Python tracer it replaced on 2026-12-25 (the same streamlines; 4-5x faster on three
photos, ``benchmarks/bench_tone_strokes.py``). ``tests/vectorize/test_streamlines_jit.py`` checks the
compiled loop against the same code run as plain Python.

The family's state: the flow's doubled-angle fields ``cc``, ``ss`` (padded by one pixel), where
it may draw (``allow``), the separations ``dsep`` and test distances ``dtest``, the stamping
reach, and the distance raster ``field`` (one node every ``res`` px, a margin of ``m`` nodes:
node (i, j) at flat index ``i nw + j + off``) holding the distance to the nearest stamped point
of the accepted streamlines (float32). See :mod:`vectorize._streamlines` for the method.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

__all__ = ["trace_family"]

_KEY = 1 << 20


@njit(cache=True, fastmath=False, nogil=True)
def _sample(cc, ss, wp, x, y, rx, ry, fbx, fby):  # pragma: no cover - compiled
    """(ok, ux, uy): the flow's direction at (x, y) turned onward, the fallback direction where
    the four pixels are zero, ok False where they cancel."""
    fx, fy = x + 0.5, y + 0.5
    j, i = int(fx), int(fy)
    a, b = fx - j, fy - i
    a1, b1 = 1.0 - a, 1.0 - b
    k = i * wp + j
    c = (cc[k] * a1 + cc[k + 1] * a) * b1 + (cc[k + wp] * a1 + cc[k + wp + 1] * a) * b
    s = (ss[k] * a1 + ss[k + 1] * a) * b1 + (ss[k + wp] * a1 + ss[k + wp + 1] * a) * b
    n = math.hypot(c, s)
    if n > 1e-3:
        c = 0.5 * c / n
        ux, uy = math.sqrt(0.5 + c), math.sqrt(0.5 - c)
        if s < 0.0:
            uy = -uy
    else:
        for q in (k, k + 1, k + wp, k + wp + 1):
            if cc[q] != 0.0 or ss[q] != 0.0:
                return False, 0.0, 0.0
        ux, uy = fbx, fby
    if ux * rx + uy * ry >= 0.0:
        return True, ux, uy
    return True, -ux, -uy


@njit(cache=True, fastmath=False, nogil=True)
def _field_at(field, nw, off, inv, x, y):  # pragma: no cover - compiled
    u, v = x * inv, y * inv
    j, i = int(u), int(v)
    a, b, q = u - j, v - i, i * nw + j + off
    return (field[q] * (1 - a) + field[q + 1] * a) * (1 - b) + (field[q + nw] * (1 - a) + field[q + nw + 1] * a) * b


@njit(cache=True, fastmath=False, nogil=True)
def _put(own, pts, count, px, py, ics):  # pragma: no cover - compiled
    """Record a point under its cell of the own test (cells of ``1 / ics`` px): ``own`` =
    (heads (one per cell, -1 for none), cells touched, grid width, grid height), ``pts`` =
    (u, v, next) the points in cells, chained per cell."""
    heads, touched, gw = own[0], own[1], own[2][0]
    u, v = px * ics, py * ics
    cell = int(v) * gw + int(u)
    pu, pv, nxt = pts
    pu[count], pv[count] = u, v
    nxt[count] = heads[cell]
    if heads[cell] < 0:
        touched[own[2][2]] = cell
        own[2][2] += 1
    heads[cell] = count
    return count + 1


@njit(cache=True, fastmath=False, nogil=True)
def _near_own(own, pts, u, v, r):  # pragma: no cover - compiled
    """Whether a recorded point lies within ``r`` of (u, v), in cells."""
    heads, gw, gh = own[0], own[2][0], own[2][1]
    pu, pv, nxt = pts
    cx, cy, r2 = int(u), int(v), r * r
    k = 1 if r <= 1.0 else int(math.ceil(r))
    for yy in range(max(0, cy - k), min(gh, cy + k + 1)):
        for xx in range(max(0, cx - k), min(gw, cx + k + 1)):
            p = heads[yy * gw + xx]
            while p >= 0:
                if (pu[p] - u) * (pu[p] - u) + (pv[p] - v) * (pv[p] - v) < r2:
                    return True
                p = nxt[p]
    return False


@njit(cache=True, fastmath=False, nogil=True)
def _walk(g, f, x, y, rx, ry, opp, n_opp, lag, cs, n_max, cone, out, own):  # pragma: no cover - compiled
    """Midpoint (RK2) steps from (x, y) onward along (rx, ry) until a stop rule: the image's
    edge, a disallowed pixel, another streamline nearer than d_test, the own line (points at
    least ``lag`` steps away along it, ``opp`` the other half) nearer than d_test, a kink, or
    ``n_max`` steps. While the whole line stays within 70 degrees of its first direction
    (``cone``) it cannot come back near itself and the own test is skipped. The points go to
    ``out``; returns (their count, whether it stayed in the cone)."""
    cc, ss, allow, dtest, field = g[0], g[1], g[2], g[3], g[4]
    w, h, wp, step, fbx, fby, kink, cone_cos = f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]
    nw, off, inv = int(f[8]), int(f[9]), f[10]
    iw, ih, iwp = int(w), int(h), int(wp)
    half = 0.5 * step
    ics = 1.0 / cs
    cap = n_opp + n_max + 2
    pts = (np.empty(cap), np.empty(cap), np.empty(cap, np.int64))
    meta = own[2]
    meta[0], meta[1] = int(w * ics) + 2, int(h * ics) + 2  # the grid of cells of this size
    meta[2] = 0
    count = 0
    ax, ay, far = rx, ry, lag * step * cone_cos
    if not cone:
        for p in range(lag, n_opp):
            count = _put(own, pts, count, opp[p, 0], opp[p, 1], ics)
    m = 0
    for n in range(1, n_max + 1):
        ok, ux, uy = _sample(cc, ss, iwp, x, y, rx, ry, fbx, fby)
        if not ok:
            break
        mx, my = x + half * ux, y + half * uy
        if not (0.0 <= mx < w and 0.0 <= my < h):
            break
        ok, bx, by = _sample(cc, ss, iwp, mx, my, ux, uy, fbx, fby)
        if not ok:
            break
        nx, ny = x + step * bx, y + step * by
        if bx * rx + by * ry < kink or not (0.0 <= nx < w and 0.0 <= ny < h):
            break
        k = int(ny) * iw + int(nx)
        if not allow[k]:
            break
        dt = dtest[k]
        if _field_at(field, nw, off, inv, nx, ny) < dt:
            break
        if not cone:
            if 0 <= lag - n < n_opp:
                count = _put(own, pts, count, opp[lag - n, 0], opp[lag - n, 1], ics)
            if n - lag >= 1:
                count = _put(own, pts, count, out[n - lag - 1, 0], out[n - lag - 1, 1], ics)
        elif bx * ax + by * ay < cone_cos or dt > far:
            cone = False
            for p in range(max(0, lag - n), n_opp):
                count = _put(own, pts, count, opp[p, 0], opp[p, 1], ics)
            for p in range(0, max(0, n - lag)):
                count = _put(own, pts, count, out[p, 0], out[p, 1], ics)
        if count and not cone and _near_own(own, pts, nx * ics, ny * ics, dt * ics):
            break
        out[m, 0], out[m, 1] = nx, ny
        m += 1
        x, y, rx, ry = nx, ny, bx, by
    heads, touched = own[0], own[1]
    for i in range(meta[2]):  # the grid empty again for the next walk
        heads[touched[i]] = -1
    return m, cone


@njit(cache=True, fastmath=False, nogil=True)
def _trace(g, f, sx, sy, cap, dt_max, own):  # pragma: no cover - compiled
    """The streamline through a seed, both ways: (n, 2) points in order."""
    w = int(f[0])
    ok, d0, d1 = _sample(g[0], g[1], int(f[2]), sx, sy, f[4], f[5], f[4], f[5])
    if not ok:
        line = np.empty((1, 2))
        line[0, 0], line[0, 1] = sx, sy
        return line
    step = f[3]
    dt = g[3][int(sy) * w + int(sx)]
    lag, cs = max(2, int(math.ceil(3.0 * dt / step))), max(min(2 * dt, dt_max), step)
    opp = np.empty((cap + 1, 2))
    opp[0, 0], opp[0, 1] = sx, sy
    fwd = np.empty((cap, 2))
    nf, cone = _walk(g, f, sx, sy, d0, d1, opp, 1, lag, cs, cap, True, fwd, own)
    opp[1:nf + 1] = fwd[:nf]
    bwd = np.empty((cap, 2))
    nb, _ = _walk(g, f, sx, sy, -d0, -d1, opp, nf + 1, lag, cs, cap - nf, cone, bwd, own)
    line = np.empty((nb + 1 + nf, 2))
    for i in range(nb):
        line[i] = bwd[nb - 1 - i]
    line[nb, 0], line[nb, 1] = sx, sy
    line[nb + 1:] = fwd[:nf]
    return line


@njit(cache=True, fastmath=False, nogil=True)
def _stamp(field, nw, off, inv, res, pts, rad):  # pragma: no cover - compiled
    """Every node within ``rad`` (n,) px of the points (n, 2) takes the distance to the nearest."""
    res32 = np.float32(res)
    for p in range(pts.shape[0]):
        u0, u1 = pts[p, 0] * inv, pts[p, 1] * inv
        b0, b1 = math.floor(u0), math.floor(u1)
        f0, f1 = np.float32(u0 - b0), np.float32(u1 - b1)
        rr = np.float32(rad[p] * inv)
        r2 = rr * rr
        flat = int(b1) * nw + int(b0) + off
        c = int(math.ceil(rad[p] * inv))
        lim = (c + 0.7072) ** 2
        for oy in range(-c, c + 2):
            for ox in range(-c, c + 2):
                if (ox - 0.5) ** 2 + (oy - 0.5) ** 2 > lim:
                    continue
                dx, dy = np.float32(ox) - f0, np.float32(oy) - f1
                d2 = dx * dx
                d2 += dy * dy
                if d2 <= r2:
                    q = flat + oy * nw + ox
                    v = np.float32(math.sqrt(d2)) * res32
                    if v < field[q]:
                        field[q] = v


@njit(cache=True, fastmath=False, nogil=True)
def _accept(g, f, reach, pts, sub, stride):  # pragma: no cover - compiled
    """Stamp an accepted streamline into the field (points about ``res`` px apart)."""
    w, h = int(f[0]), int(f[1])
    nw, off, inv, res = int(f[8]), int(f[9]), f[10], f[11]
    n = pts.shape[0]
    if sub > 0 and n > 1:
        dense = np.empty(((n - 1) * sub + 1, 2))
        for i in range(n - 1):
            for s in range(sub):
                t = s / sub
                for c in range(2):
                    dense[i * sub + s, c] = pts[i, c] * (1 - t) + pts[i + 1, c] * t
        dense[(n - 1) * sub] = pts[n - 1]
    else:
        dense = pts[::stride].copy()
    rad = np.empty(dense.shape[0])
    for i in range(dense.shape[0]):
        ix = min(max(int(dense[i, 0]), 0), w - 1)
        iy = min(max(int(dense[i, 1]), 0), h - 1)
        rad[i] = reach[iy * w + ix]
    _stamp(g[4], nw, off, inv, res, dense, rad)


@njit(cache=True, fastmath=False, nogil=True)
def _candidates(g, f, pts, every, slack):  # pragma: no cover - compiled
    """Seed candidates d_sep away on both sides of every ``every``-th point that are valid
    now: (m, 3) [d_sep there, x, y], the plus side's first."""
    allow, dsep, field = g[2], g[5], g[4]
    w, h = int(f[0]), int(f[1])
    nw, off, inv = int(f[8]), int(f[9]), f[10]
    n = pts.shape[0]
    if n < 2:
        return np.empty((0, 3))
    idx = np.arange(0, n, every)
    k = len(idx)
    c = np.empty((2 * k, 2))
    for r in range(k):
        i = idx[r]
        t0 = pts[min(i + 1, n - 1), 0] - pts[max(i - 1, 0), 0]
        t1 = pts[min(i + 1, n - 1), 1] - pts[max(i - 1, 0), 1]
        d = dsep[int(pts[i, 1]) * w + int(pts[i, 0])]
        sc = d / max(np.hypot(t0, t1), 1e-12)
        o0, o1 = -t1 * sc, t0 * sc
        c[r, 0], c[r, 1] = pts[i, 0] + o0, pts[i, 1] + o1
        c[k + r, 0], c[k + r, 1] = pts[i, 0] - o0, pts[i, 1] - o1
    out = np.empty((2 * k, 3))
    m = 0
    one = np.float32(1)
    for r in range(2 * k):
        x, y = c[r, 0], c[r, 1]
        if not (x >= 0 and x < w and y >= 0 and y < h):
            continue
        cell = int(y) * w + int(x)
        d = dsep[cell]
        if not allow[cell]:
            continue
        # the field at (x, y) as numpy's vectorised lookup computes it: in float32
        u0, u1 = x * inv, y * inv
        j0, j1 = math.floor(u0), math.floor(u1)
        a, b = np.float32(u0 - j0), np.float32(u1 - j1)
        q = int(j1) * nw + int(j0) + off
        at = (field[q] * (one - a) + field[q + 1] * a) * (one - b) + (field[q + nw] * (one - a) + field[q + nw + 1] * a) * b
        if at >= slack * d:
            out[m, 0], out[m, 1], out[m, 2] = d, x, y
            m += 1
    return out[:m]


@njit(cache=True, fastmath=False, nogil=True)
def _family(g, f, reach, seeds, min_length, every, fail_inv, cap, dt_max, slack, sub, stride):  # pragma: no cover
    out = np.empty((1024, 2))
    ends = [0]
    failed = set()
    failed.add(-1)  # typed
    heap = [(0.0, 0, 0.0, 0.0)]
    heap.pop()
    order = 0
    step, w = f[3], int(f[0])
    # the own test's cells, at the finest size a walk uses (the step): one head per cell, and
    # the cells a walk touched (emptied after it)
    cells = (int(f[0] / step) + 3) * (int(f[1] / step) + 3)
    own = (np.full(cells, -1, np.int64), np.empty(2 * cap + 4, np.int64), np.zeros(3, np.int64))
    for si in range(seeds.shape[0]):
        heap.append((0.0, order, seeds[si, 0], seeds[si, 1]))
        order += 1
        while len(heap):
            _, _, cx, cy = heapq.heappop(heap)
            if not (0.0 <= cx < f[0] and 0.0 <= cy < f[1]):
                continue
            k = int(cy) * w + int(cx)
            if not (g[2][k] and _field_at(g[4], int(f[8]), int(f[9]), f[10], cx, cy) >= slack * g[5][k]):
                continue
            key = int(cx * fail_inv) * _KEY * 4 + int(cy * fail_inv)
            if key in failed:
                continue
            pts = _trace(g, f, cx, cy, cap, dt_max, own)
            if pts.shape[0] < 2 or (pts.shape[0] - 1) * step < min_length:
                failed.add(key)
                continue
            while ends[-1] + pts.shape[0] > out.shape[0]:
                grown = np.empty((2 * out.shape[0], 2))
                grown[:ends[-1]] = out[:ends[-1]]
                out = grown
            out[ends[-1]:ends[-1] + pts.shape[0]] = pts
            ends.append(ends[-1] + pts.shape[0])
            _accept(g, f, reach, pts, sub, stride)
            cand = _candidates(g, f, pts, every, slack)
            for r in range(cand.shape[0]):
                heapq.heappush(heap, (cand[r, 0], order, cand[r, 1], cand[r, 2]))
                order += 1
    return out[:ends[-1]], np.array(ends)


def trace_family(cc, ss, allow, dsep, field, reach, seeds, *, w, h, step, fallback, kink, cone, nw, off,
                 res, min_length, every, fail_inv, cap, dt_max, slack, sub, stride):
    """Jobard & Lefer's loop for one family (see :func:`vectorize._streamlines._family`):
    the accepted streamlines, each (n, 2) float64, in the order they were accepted. ``field``
    (float32) is updated in place."""
    g = (np.ascontiguousarray(cc, np.float64).ravel(), np.ascontiguousarray(ss, np.float64).ravel(),
         np.ascontiguousarray(allow, np.uint8).ravel(), np.ascontiguousarray(0.5 * dsep, np.float64).ravel(),
         field, np.ascontiguousarray(dsep, np.float64).ravel())
    f = np.array([w, h, w + 2, step, fallback[0], fallback[1], kink, cone, nw, off, 1.0 / res, res], np.float64)
    seeds = np.asarray(seeds, np.float64).reshape(-1, 2)
    pts, ends = _family(g, f, np.ascontiguousarray(reach, np.float64).ravel(), seeds, float(min_length),
                        int(every), float(fail_inv), int(cap), float(dt_max), float(slack), int(sub), int(stride))
    return [pts[a:b] for a, b in zip(ends[:-1], ends[1:])]
