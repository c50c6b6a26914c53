"""Tone as streamline hatching: evenly spaced streamlines of a tangent field (Jobard & Lefer 1997).

Where :func:`vectorize.hatch` draws straight parallel families (and, with ``flow=``, straight
strokes tile by tile), :func:`streamline_hatch` traces each hatching line as one continuous
streamline of the tangent field, so the hatching bends with the image and has no tile seams.
Lines are kept apart by a separation distance that follows the tone (:func:`separation`):
dense where dark, sparse where light.

Neighbour queries go through a distance raster (one node every ``min(1, spacing / 2)`` px) that
holds, at each node, the exact distance to the nearest stamped point of the accepted
streamlines of the family, stamped (vectorised, ``np.minimum.at``) within the largest separation
of the neighbourhood when a streamline is accepted; a query is then a bilinear lookup, O(1).
The tracing is pure Python (RK2 steps), the whole roughly linear in the length drawn.

Measured on this project's 2-core CPU (2026-12, shared: the spread is its load), 512 x 512,
``spacing=3``: a ramp tone (0 -> 1) with circular flow 3.0-4.3 s for ``families=1`` and
4.1-7.8 s for ``families=2``; a uniform full-ink tone (the most line, about 87,000 px)
3.3-5.5 s for one family; a synthetic photo (:func:`filters.tone_map`,
:func:`filters.structure_tensor_flow`) 3.4-5.6 s and 4.6-8.7 s. Memory: a few float64 maps of
the image's size per family (``ufunc.at`` is fast from NumPy 1.25).
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np

from sketchcore.checks import check_range
from ._hatch import pen_spacing
from ._strokes import StrokeSet

__all__ = ["streamline_hatch", "separation", "SPARSEST", "CROSS_TONE"]

#: the separation at ``min_tone`` is ``SPARSEST * spacing`` (the lightest hatching)
SPARSEST = 4.0
#: the second family (cross-hatching) is drawn only where the tone is above this
CROSS_TONE = 0.5
_FALLBACK = (math.sqrt(0.5), -math.sqrt(0.5))  # 45 deg on screen (y down) where the flow is zero
_KINK = 0.5  # cos of the largest turn of one step (60 deg): sharper turns end the streamline
_CONE = math.cos(math.radians(70))  # a line within 70 deg of one direction never meets itself
_CANDIDATES = 0.5  # seed candidates every 0.5 spacing px along an accepted line
_SEED_SLACK = 0.95  # a seed is valid at >= 0.95 d_sep from the others (curved parents)
_BIG = 1e6
_KEY = 1 << 20


def separation(tone, spacing: float = 2.0, *, min_tone: float = 0.05) -> np.ndarray:
    """The separation distance ``d_sep`` (px) of the streamlines at a tone.

    The line density ``spacing / d_sep`` (the ink coverage of one family) is affine in the tone:
    ``1 / SPARSEST`` (a quarter) at ``min_tone`` rising to 1 at tone 1, so
    ``d_sep(t) = spacing / (1/4 + 3/4 (t - min_tone) / (1 - min_tone))``: ``spacing`` at full
    ink, ``4 spacing`` at ``min_tone`` (and below, where nothing is drawn). Monotone.

    Args:
        tone: ink in [0, 1], any shape.
        spacing: the separation at full ink, px.
        min_tone: the tone of the sparsest lines, [0, 1).

    Returns:
        float64 array of ``tone``'s shape; the test distance of Jobard & Lefer is half of it.

    Example:
        >>> [round(float(v), 3) for v in separation([1.0, 0.05, 0.0], 2.0)]
        [2.0, 8.0, 8.0]
    """
    if not 0 <= min_tone < 1:
        raise ValueError(f"min_tone must be in [0, 1), got {min_tone!r}")
    t = np.clip((np.asarray(tone, np.float64) - min_tone) / (1.0 - min_tone), 0.0, 1.0)
    return spacing / (1.0 / SPARSEST + (1.0 - 1.0 / SPARSEST) * t)


def _check(tone, flow, spacing, min_tone, min_length, families, step, region, width):
    a = np.asarray(tone)
    if a.ndim != 2 or a.size == 0 or not np.issubdtype(a.dtype, np.floating) or not np.all(np.isfinite(a)):
        raise ValueError(f"tone must be a finite float array (H, W) in [0, 1], got {a.dtype} {a.shape}")
    h, w = a.shape
    f = np.asarray(flow)
    if f.shape != (h, w, 2) or not np.issubdtype(f.dtype, np.number) or not np.all(np.isfinite(f)):
        raise ValueError(f"flow must be finite unit tangents of shape ({h}, {w}, 2), got {f.dtype} {f.shape}")
    if check_range(spacing, "spacing", 0.0, math.inf, lo_open=True) < 0.5:
        raise ValueError(f"spacing must be >= 0.5 px, got {spacing!r}")
    check_range(width, "width", 0.0, math.inf, lo_open=True)
    check_range(min_tone, "min_tone", 0.0, 1.0)
    if min_tone >= 1:
        raise ValueError(f"min_tone must be in [0, 1), got {min_tone!r}")
    check_range(min_length, "min_length", 0.0, math.inf)
    if isinstance(families, bool) or families not in (1, 2):
        raise ValueError(f"families must be 1 or 2, got {families!r}")
    check_range(step, "step", 0.0, 2.0, lo_open=True)
    if region is not None:
        r = np.asarray(region)
        if r.dtype != bool or r.shape != (h, w):
            raise ValueError(f"region must be a bool mask of shape ({h}, {w}), got {r.dtype} {r.shape}")
        region = r
    return np.clip(a.astype(np.float32), 0, 1), f.astype(np.float64), region


def _view(a):
    """A flat float64 memoryview of an array: Python floats by index, as fast as a list and
    8 bytes an item."""
    return memoryview(np.ascontiguousarray(a, np.float64).ravel())


class _Field:
    """Distances from raster nodes (node (i, j) at (j res, i res) px) to the nearest stamped
    point of the accepted streamlines of one family; ``_BIG`` where none is near. A margin of
    ``m`` nodes on every side (stored at (i + m, j + m)) takes the stamps without clipping."""

    def __init__(self, h, w, res, max_rad):
        self.res, self.inv = res, 1.0 / res
        self.m = int(math.ceil(max_rad * self.inv)) + 3
        self.nw, self.nh = int(math.ceil(w / res)) + 2 + 2 * self.m, int(math.ceil(h / res)) + 2 + 2 * self.m
        self.off = self.m * self.nw + self.m  # flat index of node (0, 0)
        self.a = np.full(self.nw * self.nh, _BIG, np.float32)
        self.mv = memoryview(self.a)
        self._discs = {}

    def at(self, x, y):
        """Bilinear distance at (x, y) (inside the image)."""
        u, v, mv, nw = x * self.inv, y * self.inv, self.mv, self.nw
        j, i = int(u), int(v)
        a, b, q = u - j, v - i, i * nw + j + self.off
        return (mv[q] * (1 - a) + mv[q + 1] * a) * (1 - b) + (mv[q + nw] * (1 - a) + mv[q + nw + 1] * a) * b

    def at_many(self, pts):
        """:meth:`at` for many points (n, 2) inside the image."""
        u = pts * self.inv
        j = np.floor(u).astype(np.int64)
        f = (u - j).astype(np.float32)
        q = j[:, 1] * self.nw + j[:, 0] + self.off
        a, nw = self.a, self.nw
        return ((a[q] * (1 - f[:, 0]) + a[q + 1] * f[:, 0]) * (1 - f[:, 1])
                + (a[q + nw] * (1 - f[:, 0]) + a[q + nw + 1] * f[:, 0]) * f[:, 1])

    def _disc(self, c):
        """Offsets (x, y and flat) from a point's floor node to the nodes that can lie within
        ``c`` cells of it (of any point in that cell): ``|o - (1/2, 1/2)| <= c + sqrt(1/2)``."""
        if c not in self._discs:
            oy, ox = np.mgrid[-c:c + 2, -c:c + 2]
            keep = (ox - 0.5) ** 2 + (oy - 0.5) ** 2 <= (c + 0.7072) ** 2
            oy, ox = oy[keep], ox[keep]
            self._discs[c] = (ox.astype(np.float32), oy.astype(np.float32), oy * self.nw + ox)
        return self._discs[c]

    def stamp(self, pts, rad):
        """Record the points (n, 2) at every node within ``rad`` (n,) px of them (``rad`` at
        most the ``max_rad`` of the constructor)."""
        u = pts * self.inv
        base = np.floor(u).astype(np.int64)
        frac = (u - base).astype(np.float32)  # in cells, from the floor node
        r2 = (rad * self.inv).astype(np.float32) ** 2
        flat = base[:, 1] * self.nw + base[:, 0] + self.off
        cells = np.ceil(rad * self.inv).astype(np.int64)
        classes = np.unique(cells)
        for c in classes:
            sel = slice(None) if len(classes) == 1 else cells == c
            ox, oy, of = self._disc(int(c))
            dx, dy = ox - frac[sel, 0, None], oy - frac[sel, 1, None]
            d2 = dx * dx
            d2 += dy * dy
            keep = d2 <= r2[sel, None]
            np.minimum.at(self.a, (flat[sel, None] + of)[keep], np.sqrt(d2[keep]) * np.float32(self.res))


def _sampler(flow, w, h):
    """The flow's direction at (x, y): the doubled angles of the four pixels around it
    interpolated bilinearly (a tangent's sign does not matter there), halved, and turned onward
    (towards (rx, ry)); the fallback direction where all four are zero; None where they cancel."""
    tx, ty = flow[..., 0].astype(np.float64), flow[..., 1].astype(np.float64)
    # one pixel of edge padding: pixel (i, j) at (i + 1, j + 1), bilinear without clamping
    cc, ss = (_view(np.pad(v, 1, mode="edge")) for v in (tx * tx - ty * ty, 2 * tx * ty))
    wp = w + 2
    hyp, sqrt = math.hypot, math.sqrt

    def sample(x, y, rx, ry):
        fx, fy = x + 0.5, y + 0.5  # inside the image: in [0.5, w + 0.5) x [0.5, h + 0.5)
        j, i = int(fx), int(fy)
        a, b = fx - j, fy - i
        a1, b1 = 1.0 - a, 1.0 - b
        k = i * wp + j
        c = (cc[k] * a1 + cc[k + 1] * a) * b1 + (cc[k + wp] * a1 + cc[k + wp + 1] * a) * b
        s = (ss[k] * a1 + ss[k + 1] * a) * b1 + (ss[k + wp] * a1 + ss[k + wp + 1] * a) * b
        n = hyp(c, s)
        if n > 1e-3:
            c = 0.5 * c / n  # in [-0.5, 0.5]: the half angle's cosine and sine
            ux, uy = sqrt(0.5 + c), sqrt(0.5 - c)
            if s < 0.0:
                uy = -uy
        elif any(cc[q] or ss[q] for q in (k, k + 1, k + wp, k + wp + 1)):
            return None
        else:
            ux, uy = _FALLBACK
        return (ux, uy) if ux * rx + uy * ry >= 0.0 else (-ux, -uy)

    return sample


class _Tracer:
    """One family: the flow, where it may draw, its separations and its distance field."""

    def __init__(self, flow, allow, dsep, spacing, step, cap):
        h, w = allow.shape
        self.h, self.w, self.step, self.cap = h, w, step, cap
        self.sample = _sampler(flow, w, h)
        self.allow_np = allow
        self.allow = np.ascontiguousarray(allow, np.uint8).tobytes()
        self.dsep = dsep
        self.dsep_l, self.dtest_l = _view(dsep), _view(0.5 * dsep)
        self.dt_max = 0.5 * SPARSEST * spacing
        from scipy.ndimage import maximum_filter

        # the largest separation within reach: stamping that far serves every query near
        size = 2 * int(math.ceil(SPARSEST * spacing)) + 3
        self.res = min(1.0, spacing / 2.0)
        self.reach = maximum_filter(dsep, size=size, mode="nearest") + 1.5 * self.res
        self.field = _Field(h, w, self.res, float(self.reach.max()))

    def valid(self, x, y):
        if not (0.0 <= x < self.w and 0.0 <= y < self.h):
            return False
        k = int(y) * self.w + int(x)
        return bool(self.allow[k]) and self.field.at(x, y) >= _SEED_SLACK * self.dsep_l[k]

    def trace(self, sx, sy):
        """The streamline through a seed, both ways: (n, 2) points in order, n >= 1."""
        d = self.sample(sx, sy, *_FALLBACK)
        if d is None:
            return np.array([[sx, sy]])
        dt = self.dtest_l[int(sy) * self.w + int(sx)]
        # the own line is tested from 3 d_test behind along it, in cells of 2 d_test (at the seed)
        lag, cs = max(2, int(math.ceil(3.0 * dt / self.step))), max(min(2 * dt, self.dt_max), self.step)
        seed = (sx, sy)
        fwd, cone = self._walk(sx, sy, d[0], d[1], [seed], lag, cs, self.cap, True)
        bwd, _ = self._walk(sx, sy, -d[0], -d[1], [seed] + fwd, lag, cs, self.cap - len(fwd), cone)
        return np.array(bwd[::-1] + [seed] + fwd)

    def _walk(self, x, y, rx, ry, opp, lag, cs, n_max, cone):
        """Midpoint (RK2) steps from (x, y) onward along (rx, ry) until a stop rule: the image's
        edge, a disallowed pixel, another streamline nearer than d_test, the own line (points
        at least ``lag`` steps away along it, ``opp`` the other half) nearer than d_test, a
        kink, or ``n_max`` steps. While the whole line stays within 70 degrees of its first
        direction (``cone``) it cannot come back near itself and the own test is skipped.
        Returns the points (without the start) and whether it stayed in the cone."""
        w, h, step, half, sample = self.w, self.h, self.step, 0.5 * self.step, self.sample
        allow, dtest = self.allow, self.dtest_l
        fmv, fnw, finv, foff = self.field.mv, self.field.nw, self.field.inv, self.field.off
        ics, own, n_opp, near_own = 1.0 / cs, {}, len(opp), self._near_own

        def put(p):
            u, v = p[0] * ics, p[1] * ics
            own.setdefault(int(v) * _KEY + int(u), []).append((u, v))

        ax, ay, far = rx, ry, lag * step * _CONE
        if not cone:
            for p in opp[lag:]:
                put(p)
        out = []
        add = out.append
        for n in range(1, n_max + 1):  # n: the index of the new point along this walk (the seed is 0)
            d1 = sample(x, y, rx, ry)
            if d1 is None:
                break
            ux, uy = d1
            mx, my = x + half * ux, y + half * uy
            if not (0.0 <= mx < w and 0.0 <= my < h):
                break
            d2 = sample(mx, my, ux, uy)
            if d2 is None:
                break
            bx, by = d2
            nx, ny = x + step * bx, y + step * by
            if bx * rx + by * ry < _KINK or not (0.0 <= nx < w and 0.0 <= ny < h):
                break
            k = int(ny) * w + int(nx)
            if not allow[k]:
                break
            dt = dtest[k]
            u, v = nx * finv, ny * finv
            j, i = int(u), int(v)
            a, b, q = u - j, v - i, i * fnw + j + foff
            if (fmv[q] * (1 - a) + fmv[q + 1] * a) * (1 - b) + (fmv[q + fnw] * (1 - a) + fmv[q + fnw + 1] * a) * b < dt:
                break
            if not cone:
                if 0 <= lag - n < n_opp:
                    put(opp[lag - n])
                if n - lag >= 1:
                    put(out[n - lag - 1])
            elif bx * ax + by * ay < _CONE or dt > far:  # from here on the own test counts
                cone = False
                for p in opp[max(0, lag - n):]:
                    put(p)
                for p in out[:max(0, n - lag)]:
                    put(p)
            if own and not cone and near_own(own, nx * ics, ny * ics, dt * ics):
                break
            add((nx, ny))
            x, y, rx, ry = nx, ny, bx, by
        return out, cone

    @staticmethod
    def _near_own(own, u, v, r):
        """Whether a point of ``own`` (cells of 1, keyed by cell) lies within ``r`` of (u, v),
        in units of the cell size."""
        cx, cy, r2 = int(u), int(v), r * r
        k = 1 if r <= 1.0 else int(math.ceil(r))
        for yy in range(cy - k, cy + k + 1):
            base = yy * _KEY
            for xx in range(cx - k, cx + k + 1):
                for px, py in own.get(base + xx, ()):
                    if (px - u) * (px - u) + (py - v) * (py - v) < r2:
                        return True
        return False

    def accept(self, pts):
        """Stamp an accepted streamline into the field (points about ``res`` px apart)."""
        res, step = self.res, self.step
        if step > res and len(pts) > 1:
            sub = int(math.ceil(step / res))
            t = np.arange(sub) / sub
            dense = (pts[:-1, None] * (1 - t[:, None]) + pts[1:, None] * t[:, None]).reshape(-1, 2)
            pts = np.concatenate([dense, pts[-1:]])
        else:
            pts = pts[::max(1, int(round(res / step)))]
        ix = np.clip(pts[:, 0].astype(np.int64), 0, self.w - 1)
        iy = np.clip(pts[:, 1].astype(np.int64), 0, self.h - 1)
        self.field.stamp(pts, self.reach[iy, ix])

    def candidates(self, pts, every):
        """Seed candidates d_sep away on both sides of every ``every``-th point, less those
        that are invalid already (the field only shrinks): [d_sep there, x, y]."""
        n = len(pts)
        if n < 2:
            return []
        i = np.arange(0, n, every)
        tan = pts[np.minimum(i + 1, n - 1)] - pts[np.maximum(i - 1, 0)]
        p = pts[i]
        d = self.dsep[p[:, 1].astype(np.int64), p[:, 0].astype(np.int64)]
        off = np.stack([-tan[:, 1], tan[:, 0]], 1) * (d / np.maximum(np.hypot(tan[:, 0], tan[:, 1]), 1e-12))[:, None]
        c = np.concatenate([p + off, p - off])
        c = c[(c[:, 0] >= 0) & (c[:, 0] < self.w) & (c[:, 1] >= 0) & (c[:, 1] < self.h)]
        cx, cy = c[:, 0].astype(np.int64), c[:, 1].astype(np.int64)
        d = self.dsep[cy, cx]
        ok = self.allow_np[cy, cx] & (self.field.at_many(c) >= _SEED_SLACK * d)
        return np.column_stack([d, c])[ok].tolist()

    def dsep_at(self, x, y):
        return self.dsep_l[min(int(y), self.h - 1) * self.w + min(int(x), self.w - 1)]


def _family(tr, seeds, min_length, spacing, step):
    """Jobard & Lefer's loop: trace from a seed, then from the candidates around the accepted
    streamlines, darkest (smallest ``d_sep``) first and first in first out among equals, then
    the next initial seed (darkest first). Returns the streamlines."""
    lines, failed, heap, order = [], set(), [], itertools.count()
    every = max(1, int(round(_CANDIDATES * spacing / step)))
    fail_inv = 2.0 / spacing
    seeds = sorted(seeds, key=lambda p: tr.dsep_at(p[0], p[1]))  # stable: random among equals
    for seed in seeds:
        heap.append((0.0, next(order), seed[0], seed[1]))
        while heap:
            _, _, cx, cy = heapq.heappop(heap)
            if not tr.valid(cx, cy):
                continue
            key = (int(cx * fail_inv), int(cy * fail_inv))
            if key in failed:
                continue
            pts = tr.trace(cx, cy)
            if len(pts) < 2 or (len(pts) - 1) * step < min_length:
                failed.add(key)
                continue
            lines.append(pts)
            tr.accept(pts)
            for d, x, y in tr.candidates(pts, every):
                heapq.heappush(heap, (d, next(order), x, y))
    return lines


def _seed_grid(h, w, cell, rng):
    """A jittered grid, one seed per ``cell`` x ``cell`` px (cut at the image's edges), in
    random order."""
    gy, gx = np.mgrid[0:int(math.ceil(h / cell)), 0:int(math.ceil(w / cell))]
    lo = np.stack([gx.ravel(), gy.ravel()], 1) * cell
    size = np.minimum(cell, np.array([w, h]) - lo)
    pts = lo + rng.random((len(lo), 2)) * size
    return pts[rng.permutation(len(pts))].tolist()


def _chains(lines, step, width):
    """Quadratic Béziers through the traced points, about 4 px long, one chain per streamline."""
    m = max(1, int(round(2.0 / step)))
    ctrl, group = [], []
    for g, p in enumerate(lines):
        n = len(p)
        ends = list(range(0, n - 1, 2 * m))
        if len(ends) > 1 and n - 1 - ends[-1] < m:
            ends.pop()  # no short last stroke: the last one spans up to 3 m steps
        ends = np.array(ends + [n - 1])
        a, b = ends[:-1], ends[1:]
        mid = (a + b) // 2
        p0, p2, pm = p[a], p[b], p[mid]
        t = np.where(b - a >= 2, (mid - a) / (b - a), 0.5)[:, None]
        p1 = (pm - (1 - t) ** 2 * p0 - t ** 2 * p2) / (2 * t * (1 - t))  # B(t) passes through pm
        p1 = np.where((b - a >= 2)[:, None], p1, 0.5 * (p0 + p2))
        ctrl.append(np.stack([p0, p1, p2], 1))
        group.append(np.full(len(a), g))
    ctrl = np.concatenate(ctrl).astype(np.float32)
    n = len(ctrl)
    return StrokeSet(ctrl, np.full((n, 2), width / 2, np.float32), group=np.concatenate(group),
                     layer=np.full(n, 3, np.int64))


def streamline_hatch(tone: np.ndarray, flow: np.ndarray, *, spacing: float = 2.0, pen: float | None = None,
                     min_tone: float = 0.05, min_length: float = 6.0, families: int = 2, step: float = 0.5,
                     region: np.ndarray | None = None, width: float = 1.0, rng=0) -> StrokeSet:
    """Hatch a tone map with evenly spaced streamlines of a tangent field (Jobard & Lefer).

    Each hatching line is a streamline of ``flow`` traced both ways from a seed (midpoint RK2,
    bilinear flow whose corner signs are turned onward, ``step`` px). It stops at the image's
    edge, where the tone is ``<= min_tone``, outside ``region``, nearer than the test distance
    ``d_test = d_sep / 2`` to another streamline of its family or to a part of itself (a loop),
    at a turn of more than 60 degrees in one step, or at ``2 (H + W)`` px. The separation
    ``d_sep`` follows the tone at the point (:func:`separation`): ``spacing`` at full ink,
    ``4 spacing`` at ``min_tone``. Seeds: candidates ``d_sep`` away on both sides of the accepted
    streamlines (every ``spacing / 2`` px, first in first out), then a jittered grid of one seed
    per ``4 spacing`` px (from ``rng``) for the parts that the growth does not reach. Where the
    flow is zero at all four pixels around a point (a flat image) the lines run at 45 degrees.
    As in Jobard & Lefer, a line goes on until its neighbours are nearer than ``d_sep / 2``, so
    where it runs from dark into lighter tone the local spacing lies anywhere between
    ``d_sep / 2`` and ``2 d_sep``: the density follows the tone in steps of up to two, not
    exactly (seeds are taken darkest first, so dark areas get their full density).

    Args:
        tone: float (H, W) ink in [0, 1] (1 = full ink), e.g. :func:`filters.tone_map`.
        flow: (H, W, 2) unit tangents (tx, ty) in image coordinates (x right, y down), e.g.
            :func:`filters.structure_tensor_flow` ``(image)[0]``; the sign is ignored.
        spacing: separation of the lines at full ink, px (>= 0.5).
        pen: optional pen width in source px (:func:`pen_px`): the full-ink separation becomes
            :func:`pen_spacing` for ``families`` families (``spacing`` is ignored).
        min_tone: tone at or below which nothing is drawn, [0, 1).
        min_length: streamlines shorter than this (px) are dropped.
        families: 1, or 2 to cross-hatch: the second family follows the normal field (the
            tangent turned by 90 degrees) only where the tone is above :data:`CROSS_TONE` (0.5),
            with :func:`separation` remapped to that range (``4 spacing`` at 0.5 down to
            ``spacing`` at 1, so the ink rises without a jump); it avoids only its own lines.
        step: integration step, px, in (0, 2].
        region: optional (H, W) bool mask: lines only inside it, ending at its boundary.
        width: stroke width (px) stored as the radius (``width / 2``).
        rng: NumPy Generator or int seed of the initial seed grid (the result is deterministic
            for a given seed).

    Returns:
        :class:`StrokeSet` of quadratic Béziers through the traced points (about 4 px each),
        one chain (``group``) per streamline, ``layer`` 3; ``meta``: ``height``, ``width``,
        ``spacing`` (the full-ink separation used), ``streamlines`` (per family, a list) and
        ``mean_length`` (px). Empty where the tone is ``<= min_tone`` everywhere.

    Reference: B. Jobard, W. Lefer, "Creating Evenly-Spaced Streamlines of Arbitrary Density",
    Visualization in Scientific Computing '97, Springer, 1997, pp. 43-55.

    Example:
        >>> import numpy as np
        >>> tone = np.full((40, 40), 0.6, np.float32)
        >>> flow = np.zeros((40, 40, 2), np.float32); flow[..., 0] = 1.0  # horizontal
        >>> s = streamline_hatch(tone, flow, spacing=2.0, families=1)
        >>> bool(s.n_chains > 5), int(s.layer[0]), s.meta["streamlines"] == [s.n_chains]
        (True, 3, True)
    """
    if pen is not None:
        check_range(pen, "pen", 0.0, math.inf, lo_open=True)
        if not isinstance(families, bool) and families in (1, 2):
            spacing = pen_spacing(float(pen), int(families))
    tone, flow, region = _check(tone, flow, spacing, min_tone, min_length, families, step, region, width)
    spacing, step = float(spacing), float(step)
    h, w = tone.shape
    gen = np.random.default_rng(rng)
    allow = tone > min_tone
    if region is not None:
        allow &= region
    cap = int(2 * (h + w) / step)
    layers = [(flow, allow, separation(tone, spacing, min_tone=min_tone))]
    if families == 2:
        cross = max(CROSS_TONE, min_tone)
        normal = np.stack([-flow[..., 1], flow[..., 0]], -1)
        layers.append((normal, allow & (tone > cross), separation(tone, spacing, min_tone=cross)))
    lines, counts = [], []
    for fl, ok, dsep in layers:
        found = []
        if ok.any():
            tr = _Tracer(fl, ok, dsep, spacing, step, cap)
            found = _family(tr, _seed_grid(h, w, SPARSEST * spacing, gen), min_length, spacing, step)
        lines += found
        counts.append(len(found))
    meta = dict(height=h, width=w, spacing=spacing, streamlines=counts,
                mean_length=float(np.mean([(len(p) - 1) * step for p in lines])) if lines else 0.0)
    if not lines:
        s = StrokeSet.empty()
        s.meta.update(meta)
        return s
    out = _chains(lines, step, width)
    out.meta.update(meta)
    return out
