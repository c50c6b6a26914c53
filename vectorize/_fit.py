"""Fitting traced centerlines with chains of quadratic Béziers (nlopt + closed-form seeds)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import bezier
from ._strokes import StrokeSet
from ._trace import TracedPath

__all__ = ["FitParams", "fit_path", "fit_paths", "bezier_energy"]


@dataclass(frozen=True)
class FitParams:
    """Weights of the fitting energy ``E = fit + lam_len * length + lam_curv * int k^2 ds
    + lam_count * segments``.

    Attributes:
        tolerance: largest allowed distance (px) of a path point from its curve; a segment
            whose fit is worse is split at its worst point.
        lam_len: weight of the curve length (px); pulls curves tight, removes wiggles.
        lam_curv: weight of the integrated squared curvature (1/px); smooths bends.
        lam_count: cost of one more segment, in units of squared pixels of fit error
            summed over the points; larger merges more aggressively (fewer segments).
        corner_angle: a turn sharper than this (degrees, over ~4 px) is a corner: the chain
            keeps a sharp join there; other joins are made G1 (tangent continuous).
        smooth: Gaussian smoothing (px along the path) of skeleton points before fitting,
            which removes the staircase of the pixel grid.
    """

    tolerance: float = 1.2
    lam_len: float = 0.02
    lam_curv: float = 2.0
    lam_count: float = 6.0
    corner_angle: float = 55.0
    smooth: float = 1.5

    def __post_init__(self):
        for k in ("tolerance", "lam_len", "lam_curv", "lam_count", "smooth"):
            v = getattr(self, k)
            if not np.isfinite(v) or v < 0 or (k == "tolerance" and v == 0):
                raise ValueError(f"{k} must be a finite number {'> 0' if k == 'tolerance' else '>= 0'}, got {v!r}")
        if not 0 < self.corner_angle <= 180:
            raise ValueError(f"corner_angle must be in (0, 180], got {self.corner_angle!r}")


def bezier_energy(ctrl, pts, params: FitParams, t0=None, return_t: bool = False):
    """(fit, length, curvature) of one quadratic segment (3, 2) against its points (K, 2)."""
    t = bezier.closest_t_np(ctrl, pts, t0, steps=3 if t0 is None else 2, basis="bernstein")
    fit = float(((bezier.evaluate(ctrl, t) - pts) ** 2).sum())
    length, curv = (float(v[0]) for v in bezier.length_curvature_np(ctrl[None]))
    if return_t:
        return fit, length, curv, t
    return fit, length, curv


def _refine_nlopt(ctrl, pts, params: FitParams):
    """Minimise the segment energy over P1 with nlopt (BOBYQA), end points fixed."""
    import nlopt

    state = {"t": None}

    def energy(x, grad=None):
        c = np.stack([ctrl[0], x, ctrl[2]])
        f, ln, cv, t = bezier_energy(c, pts, params, state["t"], return_t=True)
        state["t"] = t  # warm start: successive BOBYQA points are close
        return f + params.lam_len * ln + params.lam_curv * cv

    span = float(np.linalg.norm(ctrl[2] - ctrl[0])) + 1.0
    opt = nlopt.opt(nlopt.LN_BOBYQA, 2)
    opt.set_min_objective(energy)
    opt.set_lower_bounds(list(ctrl[1] - 2 * span))
    opt.set_upper_bounds(list(ctrl[1] + 2 * span))
    opt.set_initial_step(max(0.25, 0.05 * span))
    opt.set_xtol_abs(0.05)
    opt.set_maxeval(30)
    try:
        x = opt.optimize(list(ctrl[1]))
    except Exception:  # nlopt's own roundoff / runtime errors
        return ctrl
    out = np.stack([ctrl[0], np.asarray(x), ctrl[2]])
    state["t"] = None
    return out if energy(out[1]) <= energy(ctrl[1]) else ctrl


def _closest(ctrl, seg, pts, t=None, steps: int = 3):
    """``bezier.closest_t_np(ctrl[seg], pts, t, steps=steps)``: the closest parameter of each
    point on its range's curve; compiled (:mod:`vectorize._fit_jit`, the same bits) once numba
    is loaded, which :func:`fit_paths` does for a drawing of many paths (the pen order loads it
    for those anyway)."""
    import sys

    if sys.modules.get("numba") is not None:
        from ._fit_jit import closest_t_ranges

        return closest_t_ranges(ctrl, seg, pts, t, steps=steps)
    return bezier.closest_t_np(ctrl[seg], pts, t, steps=steps)


def _polish_energy(P0, P1, P2, pts, seg, t, params: FitParams):
    """Summed segment energy and its gradient with respect to every P1 (S, 2), at fixed
    closest parameters ``t`` (the envelope theorem makes this the exact gradient at the
    optimum of t). Analytic, in numpy."""
    S = len(P1)
    _, A, Bv = bezier.power_coefficients(np.stack([P0, P1, P2], 1))
    tt = t[:, None]
    q = P0[seg] + 2 * tt * A[seg] + tt**2 * Bv[seg] - pts
    fit = float((q * q).sum())
    w = 4 * t * (1 - t)  # d|q|^2/dq . dq/dP1 = 2 q * 2 t (1 - t)
    g = np.stack([np.bincount(seg, w * q[:, i], S) for i in range(2)], 1)
    length, curv, dlength, dcurv = bezier.length_curvature_grad_np(P0, P1, P2)
    e = fit + params.lam_len * float(length.sum()) + params.lam_curv * float(curv.sum())
    g += params.lam_len * dlength + params.lam_curv * dcurv
    return e, g


def _polish_batch(segs, plists, params: FitParams, maxeval: int = 25):
    """Optimise the control points P1 of many segments at once with nlopt (L-BFGS).

    The energy is separable over segments, so one L-BFGS run over all P1 with the summed
    energy minimises every segment's energy; gradients are analytic at fixed closest
    parameters (envelope theorem), which are re-projected (Newton, warm-started) at every
    evaluation. Much faster than one derivative-free run per segment.
    """
    import nlopt

    idx = [k for k, pp in enumerate(plists) if len(pp) > 3]
    if not idx:
        return segs
    S = len(idx)
    # flat points with their segment index (no padding: segment lengths vary widely)
    seg_of = np.concatenate([np.full(len(plists[k]), r) for r, k in enumerate(idx)])
    pts = np.concatenate([plists[k] for k in idx]).astype(np.float64)
    P0 = np.array([segs[k][0] for k in idx], dtype=np.float64)
    P2 = np.array([segs[k][2] for k in idx], dtype=np.float64)
    x0 = np.array([segs[k][1] for k in idx], dtype=np.float64)
    state = {"t": None}

    def energy(x, grad):
        P1 = x.reshape(S, 2)
        t = _closest(np.stack([P0, P1, P2], 1), seg_of, pts, state["t"], steps=3 if state["t"] is None else 2)
        state["t"] = t
        e, g = _polish_energy(P0, P1, P2, pts, seg_of, t, params)
        if grad.size > 0:
            grad[:] = np.nan_to_num(g.ravel())
        return e

    opt = nlopt.opt(nlopt.LD_LBFGS, 2 * S)
    opt.set_min_objective(energy)
    opt.set_maxeval(maxeval)
    opt.set_ftol_rel(1e-6)
    try:
        x = opt.optimize(x0.ravel())
    except Exception:  # nlopt raises its own runtime_error (not a RuntimeError) on failures
        return segs  # keep the closed-form fit; never fail the trace on a polish step
    x = np.asarray(x).reshape(S, 2)
    orig = np.array([segs[k] for k in idx], dtype=np.float64)
    cand = orig.copy()
    cand[:, 1] = x
    offs = np.cumsum([len(plists[k]) for k in idx]) - np.array([len(plists[k]) for k in idx])
    e_new = _errors_flat(cand, pts, seg_of, offs)[0]
    e_old = _errors_flat(orig, pts, seg_of, offs)[0]
    # keep a polished curve only if it does not lower the fit quality below tolerance
    good = e_new <= np.maximum(params.tolerance * 1.5, e_old)
    out = list(segs)
    for r, k in enumerate(idx):
        if good[r]:
            out[k] = cand[r]
    return out


def _smooth(pts, sigma):
    if sigma <= 0 or len(pts) < 5:
        return pts
    from scipy.ndimage import gaussian_filter1d

    closed = abs(pts[0][0] - pts[-1][0]) + abs(pts[0][1] - pts[-1][1]) < 1e-6
    mode = "wrap" if closed else "nearest"
    body = pts[:-1] if closed else pts
    sm = np.stack([gaussian_filter1d(body[:, i], sigma, mode=mode) for i in range(2)], 1)
    if not closed:
        sm[0], sm[-1] = pts[0], pts[-1]  # keep the end points where the line ends
        return sm
    return np.vstack([sm, sm[:1]])


def _corners(pts, angle):
    """Indices of points where the path turns by more than ``angle`` degrees."""
    n = len(pts)
    if n < 9:
        return []
    k = 4
    v1 = pts[k:-k] - pts[: n - 2 * k]
    v2 = pts[2 * k:] - pts[k:-k]
    n1 = np.linalg.norm(v1, axis=1) + 1e-9
    n2 = np.linalg.norm(v2, axis=1) + 1e-9
    cosang = (v1 * v2).sum(1) / (n1 * n2)
    turn = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    return _turn_maxima(turn, angle, k, n)


def _turn_maxima(turn, angle, k: int, n: int) -> list:
    """The corners of one path of ``n`` points from its turn (degrees) at points ``k .. n - k``:
    the local maxima above ``angle``, at least ``k`` apart, away from the ends."""
    idx = []
    for i in np.flatnonzero(turn > angle):  # local maxima, at least k apart
        j = i + k
        if idx and j - idx[-1] < 2 * k:
            if turn[i] > turn[idx[-1] - k]:
                idx[-1] = j
            continue
        idx.append(j)
    return [int(i) for i in idx if 2 <= i <= n - 3]


def _curve_deviation(ctrl, plists, samples: int = 17) -> np.ndarray:
    """Per segment: the largest distance from a point of its curve (``samples`` values of t) to
    the nearest of its path points, the other side of the fit error. All segments at once: every
    (sample, point) pair of a segment in one flat array, reduced per sample, then per segment."""
    M = len(ctrl)
    if M == 0:
        return np.zeros(0)
    t = np.linspace(0.0, 1.0, samples)
    q = bezier.evaluate(np.repeat(np.asarray(ctrl, np.float64), samples, 0), np.tile(t, M))  # (M*samples, 2)
    n = np.array([len(pp) for pp in plists])
    pts = np.concatenate([np.asarray(pp, np.float64) for pp in plists])
    p_off = np.cumsum(n) - n
    # pair r of sample row j = seg * samples + s: point p_off[seg] + (r - start of row j)
    row_n = np.repeat(n, samples)
    row_start = np.cumsum(row_n) - row_n
    row = np.repeat(np.arange(M * samples), row_n)
    point = np.repeat(np.repeat(p_off, samples), row_n) + (np.arange(len(row)) - row_start[row])
    d2 = ((q[row] - pts[point]) ** 2).sum(-1)
    near = np.minimum.reduceat(d2, row_start)  # per sample: its nearest path point
    return np.sqrt(near.reshape(M, samples).max(1))


def _make_g1(segs):
    """Rotate the two control points around each join onto a common tangent line."""
    for i in range(len(segs) - 1):
        a, b = segs[i], segs[i + 1]
        j = a[2]
        u = j - a[1]
        v = b[1] - j
        nu, nv = np.linalg.norm(u), np.linalg.norm(v)
        if nu < 1e-6 or nv < 1e-6:
            continue
        d = u / nu + v / nv
        nd = np.linalg.norm(d)
        if nd < 1e-6:
            continue
        d /= nd
        a[1] = j - d * nu
        b[1] = j + d * nv
    return segs


# --- batched fitting: many point ranges of one flat point array at once ------------------

def _gather(starts, ends):
    """Flat point indices of the inclusive ranges [starts, ends], their range ids and offsets."""
    n = ends - starts + 1
    seg = np.repeat(np.arange(len(n)), n)
    offs = np.cumsum(n) - n
    idx = starts[seg] + (np.arange(int(n.sum())) - offs[seg])
    return idx, seg, offs


def _seed_flat(P, starts, ends):
    """Closed-form least-squares segments (see :func:`_seed`) of many ranges of ``P``.

    Ranges of at most 3 points get a straight segment. Returns (ctrl (S, 3, 2), idx, seg,
    offs, t) where ``idx``/``seg`` are the flat point indices and their range ids and ``t``
    the closest parameters of the points on their segment (None if not computed).
    """
    idx, seg, offs = _gather(starts, ends)
    pts = P[idx]
    S = len(starts)
    p0, p2 = P[starts], P[ends]
    step = np.r_[0.0, np.linalg.norm(np.diff(pts, axis=0), axis=1)]
    step[offs] = 0.0
    cum = np.cumsum(step)
    cum -= cum[offs][seg]
    total = cum[offs + (ends - starts)]
    n = ends - starts + 1
    local = np.arange(len(idx)) - offs[seg]
    t = np.where(total[seg] > 0, cum / np.where(total > 0, total, 1.0)[seg], local / np.maximum(n - 1, 1)[seg])
    p1 = (p0 + p2) / 2
    for _ in range(2):
        w = 2 * (1 - t) * t
        r = pts - ((1 - t) ** 2)[:, None] * p0[seg] - (t**2)[:, None] * p2[seg]
        den = np.bincount(seg, w * w, S)
        num = np.stack([np.bincount(seg, w * r[:, i], S) for i in range(2)], 1)
        p1 = np.where((den > 1e-12)[:, None], num / np.maximum(den, 1e-12)[:, None], (p0 + p2) / 2)
        t = _closest(np.stack([p0, p1, p2], 1), seg, pts, t, steps=3)
    straight = n <= 3
    p1[straight] = (p0[straight] + p2[straight]) / 2
    if straight.any():
        t = None  # straight segments changed: re-project from the coarse grid
    return np.stack([p0, p1, p2], 1), idx, seg, offs, t


def _errors_flat(ctrl, pts, seg, offs, t=None):
    """Per range: max distance, its local index, and the summed squared distance (closest
    parameters ``t`` are computed when not given)."""
    c = ctrl[seg]
    if t is None:
        t = _closest(ctrl, seg, pts)
    d2 = ((bezier.evaluate(c, t) - pts) ** 2).sum(1)
    emax2 = np.maximum.reduceat(d2, offs)
    hit = np.flatnonzero(d2 >= emax2[seg])
    _, first = np.unique(seg[hit], return_index=True)
    arg = hit[first] - offs
    return np.sqrt(emax2), arg, np.bincount(seg, d2, len(offs))


def _energy_flat(P, starts, ends, params: FitParams):
    ctrl, idx, seg, offs, t = _seed_flat(P, starts, ends)
    emax, arg, fit = _errors_flat(ctrl, P[idx], seg, offs, t)
    ln, cv = bezier.length_curvature_np(ctrl)
    return ctrl, emax, arg, fit + params.lam_len * ln + params.lam_curv * cv


def _split_ranges(P, starts, ends, params: FitParams):
    """Recursive splitting of every range at once, level by level: a range whose
    closed-form segment misses a point by more than the tolerance is split at its worst
    point. Returns the final ranges sorted by start."""
    done_s, done_e = [], []
    s, e = starts.astype(np.int64), ends.astype(np.int64)
    for depth in range(14):
        if not len(s):
            break
        n = e - s + 1
        ctrl, idx, seg, offs, t = _seed_flat(P, s, e)
        emax, arg, _ = _errors_flat(ctrl, P[idx], seg, offs, t)
        split = (emax > params.tolerance) & (n >= 6) & (depth <= 12)
        done_s.append(s[~split])
        done_e.append(e[~split])
        k = s[split] + np.clip(arg[split], 2, n[split] - 3)
        s = np.concatenate([s[split], k])
        e = np.concatenate([k, e[split]])
    s_all = np.concatenate(done_s + [s])
    e_all = np.concatenate(done_e + [e])
    order = np.argsort(s_all, kind="stable")
    return s_all[order], e_all[order]


def _merge_ranges(P, starts, ends, piece, params: FitParams):
    """Merge adjacent segments of the same piece while one curve lowers the energy (the
    ``lam_count`` saving included), best merges first, in rounds of non-overlapping merges."""
    s, e = starts.copy(), ends.copy()
    _, _, _, en = _energy_flat(P, s, e, params)
    for _ in range(64):
        pair = np.flatnonzero(piece[:-1] == piece[1:])
        if not len(pair):
            break
        _, emax, _, em = _energy_flat(P, s[pair], e[pair + 1], params)
        gain = en[pair] + en[pair + 1] + params.lam_count - em
        ok = (emax <= 2.0 * params.tolerance) & (gain >= 0)
        if not ok.any():
            break
        g = np.full(len(s) + 1, -np.inf)  # gain of merging segment i with i + 1
        g[pair[ok]] = gain[ok]
        left = np.r_[-np.inf, g[:-1]]
        cand = pair[ok]
        # a merge goes ahead when it beats both overlapping neighbours (ties: the left one)
        take = cand[(g[cand] > left[cand]) & (g[cand] >= g[cand + 1])]
        if not len(take):
            break
        e[take] = e[take + 1]
        en[take] = (em[ok])[np.searchsorted(cand, take)]
        drop = np.zeros(len(s), bool)
        drop[take + 1] = True
        s, e, en, piece = s[~drop], e[~drop], en[~drop], piece[~drop]
    return s, e, piece


def _prepare(path: TracedPath, params: FitParams):
    """Points (smoothed, duplicates removed), widths and corner cuts of one path (the
    reference for :func:`_prepare_all`, which does every path at once with the same bits)."""
    pts = np.asarray(path.points, dtype=np.float64)
    widths = np.asarray(path.widths, dtype=np.float64)
    if len(pts) < 2:
        return None
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
    pts, widths = pts[keep], widths[keep]
    if len(pts) < 2:
        return None
    pts = _smooth(pts, params.smooth)
    cuts = [0] + _corners(pts, params.corner_angle) + [len(pts) - 1]
    return pts, widths, cuts


def _smooth_flat(P, off, n, sigma):
    """:func:`_smooth` of every path ``P[off[i] : off[i] + n[i]]`` at once: each path is padded
    as its mode would extend it (``nearest``, or ``wrap`` for a closed one) by the Gaussian's
    radius, and one 1-D filter runs over the padded paths end to end. The filter's output at a
    point reads only its radius, so each point gets the bits of its own path's filter."""
    from scipy.ndimage import gaussian_filter1d

    P = P.copy()
    do = (n >= 5) if sigma > 0 else np.zeros(len(n), bool)
    if not do.any():
        return P
    off, n = off[do], n[do]
    first, last = P[off], P[off + n - 1]
    closed = np.abs(first - last).sum(1) < 1e-6
    body = n - closed  # a closed path's last point repeats its first
    r = int(4.0 * float(sigma) + 0.5)  # scipy's radius at truncate=4
    m = body + 2 * r
    seg = np.repeat(np.arange(len(n)), m)
    pos = np.arange(int(m.sum())) - (np.cumsum(m) - m)[seg] - r  # index in its path, unpadded
    b = body[seg]
    src_i = np.where(closed[seg], pos % b, np.clip(pos, 0, b - 1))
    padded = P[off[seg] + src_i]
    sm = np.stack([gaussian_filter1d(padded[:, i], sigma, mode="nearest") for i in range(2)], 1)
    inner = (pos >= 0) & (pos < b)
    P[(off[seg] + pos)[inner]] = sm[inner]
    opened = ~closed
    P[(off + n - 1)[closed]] = P[off[closed]]  # the repeated first point, smoothed with it
    P[off[opened]], P[(off + n - 1)[opened]] = first[opened], last[opened]  # ends stay put
    return P


def _corners_flat(P, off, n, angle):
    """:func:`_corners` of every path ``P[off[i] : off[i] + n[i]]``: the turn at every point of
    every path in one array, then the local maxima per path that has any."""
    k = 4
    cuts = [[] for _ in n]
    ok = n >= 9
    if not ok.any():
        return cuts
    m = np.where(ok, n - 2 * k, 0)
    base = np.cumsum(m) - m  # where each path's turns start in ``turn``
    seg = np.repeat(np.arange(len(n)), m)
    i = off[seg] + (np.arange(int(m.sum())) - base[seg])
    v1 = P[i + k] - P[i]
    v2 = P[i + 2 * k] - P[i + k]
    n1 = np.linalg.norm(v1, axis=1) + 1e-9
    n2 = np.linalg.norm(v2, axis=1) + 1e-9
    cosang = (v1 * v2).sum(1) / (n1 * n2)
    turn = np.degrees(np.arccos(np.clip(cosang, -1, 1)))
    hot = np.flatnonzero(turn > angle)
    if not len(hot):
        return cuts
    for g in np.unique(seg[hot]):
        cuts[g] = _turn_maxima(turn[base[g] : base[g] + m[g]], angle, k, int(n[g]))
    return cuts


def _prepare_all(paths, params: FitParams):
    """:func:`_prepare` of every path at once: (points P, widths, offsets, lengths, path index,
    corner cuts) of the paths with two or more distinct points, concatenated."""
    raw = [np.asarray(p.points, dtype=np.float64).reshape(-1, 2) for p in paths]
    rw = [np.asarray(p.widths, dtype=np.float64).reshape(-1) for p in paths]
    sizes = np.array([len(p) for p in raw], np.int64)
    if not len(raw) or not sizes.sum():
        return None
    P, W = np.concatenate(raw), np.concatenate(rw)
    start = np.cumsum(sizes) - sizes
    keep = np.r_[True, np.linalg.norm(np.diff(P, axis=0), axis=1) > 1e-9]
    keep[start[sizes > 0]] = True
    path_of = np.repeat(np.arange(len(raw)), sizes)
    n = np.bincount(path_of[keep], minlength=len(raw))
    good = n >= 2
    keep &= good[path_of]
    P, W, n, which = P[keep], W[keep], n[good], np.flatnonzero(good)
    off = np.cumsum(n) - n
    P = _smooth_flat(P, off, n, params.smooth)
    return P, W, off, n, which, _corners_flat(P, off, n, params.corner_angle)


def fit_path(path: TracedPath, params: FitParams = FitParams(), *,
             polish: str = "lbfgs") -> tuple[np.ndarray, np.ndarray]:
    """Fit one traced path with a chain of quadratic Béziers (see :func:`fit_paths`).

    Returns:
        (control (K, 3, 2), radius (K, 2)) in pixels.
    """
    s = fit_paths([path], params, polish=polish)
    return s.control, s.radius


def fit_paths(paths, params: FitParams = FitParams(), *, color=(0.0, 0.0, 0.0),
              polish: str = "lbfgs") -> StrokeSet:
    """Fit every traced path with a chain of quadratic Béziers; one chain (``group``) per path.

    Each path is smoothed (``params.smooth``) and cut at detected corners; each piece is
    split recursively at its worst point while the closed-form least-squares segment misses a
    point by more than ``params.tolerance``; adjacent segments are merged while one curve
    lowers the energy (the ``lam_count`` saving included); every final segment's control
    point is then optimised by nlopt on the full energy (``polish="lbfgs"``: gradient-based,
    all segments of all paths at once; ``"bobyqa"``: derivative-free, one segment at a time;
    ``"none"``), and smooth joins are made G1. Splitting and merging run on all pieces of all
    paths at once (vectorised over a flat point array).
    """
    if polish not in ("lbfgs", "bobyqa", "none"):
        raise ValueError(f"polish must be 'lbfgs', 'bobyqa' or 'none', got {polish!r}")
    paths = list(paths)
    from ._order import PYTHON_BELOW, have_numba

    if len(paths) >= PYTHON_BELOW and have_numba():  # numba pays here (and the pen order loads it)
        from . import _fit_jit  # noqa: F401
    prep = _prepare_all(paths, params)
    if prep is None:
        return StrokeSet.empty()
    P, Wd, off, n, which, corner = prep
    p_start, p_end, p_path = [], [], []
    for o, m, g, cs in zip(off.tolist(), n.tolist(), which.tolist(), corner):
        cuts = [0] + cs + [m - 1]
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            if hi > lo:
                p_start.append(o + lo)
                p_end.append(o + hi)
                p_path.append(g)
    if not p_start:
        return StrokeSet.empty()
    p_start, p_end = np.asarray(p_start), np.asarray(p_end)
    s, e = _split_ranges(P, p_start, p_end, params)
    piece = np.searchsorted(p_start, s, side="right") - 1
    s, e, piece = _merge_ranges(P, s, e, piece, params)
    ctrl = _seed_flat(P, s, e)[0]
    segs = list(ctrl)
    plists = [P[a : b + 1] for a, b in zip(s, e)]
    if polish == "bobyqa":
        segs = [_refine_nlopt(sg, pp, params) if len(pp) > 3 else sg for sg, pp in zip(segs, plists)]
    elif polish == "lbfgs":
        segs = _polish_batch(segs, plists, params)
    ctrl = np.asarray(segs, np.float64)
    pre = ctrl.copy()
    # G1 joins inside each corner-free piece
    bounds = np.flatnonzero(np.r_[True, piece[1:] != piece[:-1], True])
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b - a > 1:
            ctrl[a:b] = _make_g1([c.copy() for c in ctrl[a:b]])
    # a G1 rotation may swing a segment's control point out (a bulge away from every path
    # point, which the point-to-curve error does not see): where the curve now strays from its
    # points by more than the tolerance (and more than before), keep the segment as fitted
    moved = np.flatnonzero(np.abs(ctrl[:, 1] - pre[:, 1]).max(1) > 1e-9)
    if len(moved):
        after = _curve_deviation(ctrl[moved], [plists[k] for k in moved])
        before = _curve_deviation(pre[moved], [plists[k] for k in moved])
        bad = moved[after > np.maximum(before, params.tolerance) + 1e-9]
        ctrl[bad, 1] = pre[bad, 1]
    # width at each end: median over the first / last third of the points (at most 9)
    m = np.clip((e - s + 1) // 3, 2, 9)
    k = np.arange(9)[None]
    inside = k < m[:, None]
    w0 = np.where(inside, Wd[np.minimum(s[:, None] + k, e[:, None])], np.nan)
    w1 = np.where(inside, Wd[np.maximum(e[:, None] - k, s[:, None])], np.nan)
    radius = np.maximum(0.5, np.stack([np.nanmedian(w0, 1), np.nanmedian(w1, 1)], 1) / 2)
    n = len(ctrl)
    return StrokeSet(ctrl.astype(np.float32), radius.astype(np.float32), np.ones((n, 2), np.float32),
                     np.tile(np.asarray(color, np.float32), (n, 1)),
                     np.asarray(p_path, np.int64)[piece])
