"""Tone as streamline hatching: evenly spaced streamlines of a tangent field (Jobard & Lefer 1997).

Where :func:`vectorize.hatch` draws straight parallel families (and, with ``flow=``, straight
strokes tile by tile), :func:`streamline_hatch` traces each hatching line as one continuous
streamline of the tangent field, so the hatching bends with the image and has no tile seams.
Lines are kept apart by a separation distance that follows the tone (:func:`separation`):
dense where dark, sparse where light.

Neighbour queries go through a distance raster (one node every ``min(1, spacing / 2)`` px) that
holds, at each node, the exact distance to the nearest stamped point of the accepted
streamlines of the family, stamped within the largest separation of the neighbourhood when a
streamline is accepted; a query is then a bilinear lookup, O(1). The tracing (RK2 steps, the
whole roughly linear in the length drawn) runs compiled by numba
(:mod:`vectorize._streamlines_jit`; since 2026-12-25, the same streamlines as the pure-Python
tracer before it, 4-5x faster on three photos: ``benchmarks/bench_tone_strokes.py``, docs/plotter.md).
Memory: a few float64 maps of the image's size per family.
"""

from __future__ import annotations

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


def _family(flow, allow, dsep, spacing, step, cap, seeds, min_length):
    """Jobard & Lefer's loop for one family: trace from a seed, then from the candidates around
    the accepted streamlines, darkest (smallest ``d_sep``) first and first in first out among
    equals, then the next initial seed (darkest first). Returns the streamlines, each (n, 2).

    The loop runs compiled (:func:`vectorize._streamlines_jit.trace_family`): each step a
    midpoint (RK2) step along the flow; a line stops at the image's edge, a disallowed pixel,
    another streamline nearer than d_test, its own line (points at least ``lag`` steps back)
    nearer than d_test, a kink, or ``cap`` steps. Neighbour queries read a distance raster (one
    node every ``min(1, spacing / 2)`` px, a margin of nodes for the stamps) holding the exact
    distance to the nearest stamped point of the accepted streamlines, stamped within the
    largest separation nearby when a line is accepted."""
    from scipy.ndimage import maximum_filter

    from ._streamlines_jit import trace_family

    h, w = allow.shape
    tx, ty = flow[..., 0].astype(np.float64), flow[..., 1].astype(np.float64)
    # the doubled angles (a tangent's sign does not matter there), one pixel of edge padding
    cc, ss = (np.pad(v, 1, mode="edge") for v in (tx * tx - ty * ty, 2 * tx * ty))
    # the largest separation within reach: stamping that far serves every query near
    size = 2 * int(math.ceil(SPARSEST * spacing)) + 3
    res = min(1.0, spacing / 2.0)
    reach = maximum_filter(dsep, size=size, mode="nearest") + 1.5 * res
    m = int(math.ceil(float(reach.max()) * (1.0 / res))) + 3
    nw, nh = int(math.ceil(w / res)) + 2 + 2 * m, int(math.ceil(h / res)) + 2 + 2 * m
    field = np.full(nw * nh, _BIG, np.float32)
    flat = dsep.ravel()
    seeds = sorted(seeds, key=lambda p: flat[min(int(p[1]), h - 1) * w + min(int(p[0]), w - 1)])  # stable
    return trace_family(cc, ss, allow, dsep, field, reach, seeds, w=w, h=h, step=step, fallback=_FALLBACK,
                        kink=_KINK, cone=_CONE, nw=nw, off=m * nw + m, res=res, min_length=min_length,
                        every=max(1, int(round(_CANDIDATES * spacing / step))), fail_inv=2.0 / spacing,
                        cap=cap, dt_max=0.5 * SPARSEST * spacing, slack=_SEED_SLACK,
                        sub=int(math.ceil(step / res)) if step > res else 0, stride=max(1, int(round(res / step))))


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
            found = _family(fl, ok, dsep, spacing, step, cap, _seed_grid(h, w, SPARSEST * spacing, gen), min_length)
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
