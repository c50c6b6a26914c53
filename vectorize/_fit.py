"""Fitting traced centerlines with chains of quadratic Béziers (nlopt + closed-form seeds)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


_TS = np.linspace(0.0, 1.0, 9)


def _bez(ctrl, t):
    t = t[:, None]
    return (1 - t) ** 2 * ctrl[0] + 2 * (1 - t) * t * ctrl[1] + t**2 * ctrl[2]


_GRID = np.linspace(0, 1, 11)
_W = np.full(len(_TS), 1.0 / (len(_TS) - 1))
_W[[0, -1]] *= 0.5  # trapezoid weights on _TS


def _closest_t(ctrl, pts, t0=None, steps: int = 3):
    """Closest t per point: coarse seeding (or a warm start) + Newton steps (numpy)."""
    if t0 is None:
        b = _bez(ctrl, _GRID)
        t = _GRID[np.argmin(((pts[:, None] - b[None]) ** 2).sum(-1), axis=1)]
    else:
        t = t0.copy()
    a = ctrl[1] - ctrl[0]
    bb = ctrl[2] - 2 * ctrl[1] + ctrl[0]
    for _ in range(steps):
        q = _bez(ctrl, t) - pts
        d1 = 2 * (a + t[:, None] * bb)
        d2 = 2 * bb
        f = (q * d1).sum(1)
        fp = (d1 * d1).sum(1) + (q * d2).sum(1)
        t = np.clip(t - f / np.where(np.abs(fp) > 1e-12, fp, 1e-12), 0, 1)
    return t


def bezier_energy(ctrl, pts, params: FitParams, t0=None, return_t: bool = False):
    """(fit, length, curvature) of one quadratic segment against its points."""
    t = _closest_t(ctrl, pts, t0, steps=3 if t0 is None else 2)
    fit = float(((_bez(ctrl, t) - pts) ** 2).sum())
    a = ctrl[1] - ctrl[0]
    bb = ctrl[2] - 2 * ctrl[1] + ctrl[0]
    d1 = 2 * (a[None] + _TS[:, None] * bb[None])  # B'(t)
    sp = np.linalg.norm(d1, axis=1) + 1e-9
    cross = np.abs(d1[:, 0] * 2 * bb[1] - d1[:, 1] * 2 * bb[0])
    kappa = cross / sp**3
    length = float(_W @ sp)
    curv = float(_W @ (kappa**2 * sp))
    if return_t:
        return fit, length, curv, t
    return fit, length, curv


def _seed(pts):
    """Closed-form least-squares P1 with fixed end points and chord-length parameters."""
    p0, p2 = pts[0], pts[-1]
    d = np.r_[0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    t = d / d[-1] if d[-1] > 0 else np.linspace(0, 1, len(pts))
    for _ in range(2):
        w = 2 * (1 - t) * t
        r = pts - ((1 - t) ** 2)[:, None] * p0 - (t**2)[:, None] * p2
        den = float((w * w).sum())
        p1 = (w[:, None] * r).sum(0) / den if den > 1e-12 else (p0 + p2) / 2
        ctrl = np.stack([p0, p1, p2])
        t = _closest_t(ctrl, pts, t)
    return ctrl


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


def _polish_batch(segs, plists, params: FitParams, maxeval: int = 25):
    """Optimise the control points P1 of many segments at once with nlopt (L-BFGS).

    The energy is separable over segments, so one L-BFGS run over all P1 with the summed
    energy minimises every segment's energy; gradients come from torch autograd at fixed
    closest parameters (envelope theorem), which are re-projected (Newton, no gradient) at
    every evaluation. Much faster than one derivative-free run per segment.
    """
    import nlopt
    import torch

    idx = [k for k, pp in enumerate(plists) if len(pp) > 3]
    if not idx:
        return segs
    S = len(idx)
    # flat points with their segment index (no padding: segment lengths vary widely)
    seg_of = np.concatenate([np.full(len(plists[k]), r) for r, k in enumerate(idx)])
    pts = np.concatenate([plists[k] for k in idx]).astype(np.float64)
    P0 = torch.tensor(np.array([segs[k][0] for k in idx]), dtype=torch.float64)
    P2 = torch.tensor(np.array([segs[k][2] for k in idx]), dtype=torch.float64)
    x0 = np.array([segs[k][1] for k in idx], dtype=np.float64)
    Pt = torch.tensor(pts)
    sid = torch.tensor(seg_of, dtype=torch.long)
    ts = torch.tensor(_TS)[None, :, None]
    W = torch.tensor(_W)
    P0p, P2p = P0[sid], P2[sid]
    state = {"t": None}

    def closest(P1):
        with torch.no_grad():
            A = (P1 - P0)[sid]
            Bv = (P2 - 2 * P1 + P0)[sid]
            if state["t"] is None:
                g = torch.tensor(_GRID)[None, :, None]
                b = P0p[:, None] + 2 * g * A[:, None] + g**2 * Bv[:, None]
                t = torch.tensor(_GRID)[((Pt[:, None] - b) ** 2).sum(-1).argmin(-1)]
                steps = 3
            else:
                t, steps = state["t"], 2
            for _ in range(steps):
                q = P0p + 2 * t[:, None] * A + t[:, None] ** 2 * Bv - Pt
                d1 = 2 * (A + t[:, None] * Bv)
                f = (q * d1).sum(-1)
                fp = (d1 * d1).sum(-1) + 2 * (q * Bv).sum(-1)
                t = (t - f / torch.where(fp.abs() > 1e-12, fp, torch.full_like(fp, 1e-12))).clamp(0, 1)
            state["t"] = t
            return t

    def energy(x, grad):
        P1 = torch.tensor(x.reshape(S, 2), requires_grad=True)
        t = closest(P1.detach())
        A = P1 - P0
        Bv = P2 - 2 * P1 + P0
        tt = t[:, None]
        q = P0p + 2 * tt * A[sid] + tt**2 * Bv[sid] - Pt
        fit = (q * q).sum()
        d1 = 2 * (A[:, None] + ts * Bv[:, None])  # (S, T, 2)
        sp = torch.sqrt((d1 * d1).sum(-1) + 1e-6).clamp(min=1e-2)
        cross = d1[..., 0] * 2 * Bv[:, None, 1] - d1[..., 1] * 2 * Bv[:, None, 0]
        kap2 = cross**2 / sp**6
        e = fit + params.lam_len * (sp * W).sum() + params.lam_curv * (kap2 * sp * W).sum()
        if grad.size > 0:
            (g,) = torch.autograd.grad(e, P1)
            grad[:] = np.nan_to_num(g.numpy().ravel())
        return float(e.detach())

    opt = nlopt.opt(nlopt.LD_LBFGS, 2 * S)
    opt.set_min_objective(energy)
    opt.set_maxeval(maxeval)
    opt.set_ftol_rel(1e-6)
    n_threads = torch.get_num_threads()
    torch.set_num_threads(1)  # small tensors: threads only add synchronisation cost
    try:
        x = opt.optimize(x0.ravel())
    except Exception:  # nlopt raises its own runtime_error (not a RuntimeError) on failures
        return segs  # keep the closed-form fit; never fail the trace on a polish step
    finally:
        torch.set_num_threads(n_threads)
    x = np.asarray(x).reshape(S, 2)
    out = list(segs)
    for r, k in enumerate(idx):
        cand = np.stack([segs[k][0], x[r], segs[k][2]])
        # keep the polished curve only if it does not lower the fit quality below tolerance
        if _max_err(cand, plists[k])[0] <= max(params.tolerance * 1.5, _max_err(segs[k], plists[k])[0]):
            out[k] = cand
    return out


def _max_err(ctrl, pts):
    t = _closest_t(ctrl, pts)
    e = np.linalg.norm(_bez(ctrl, t) - pts, axis=1)
    return float(e.max()), int(np.argmax(e))


def _fit_piece(pts, params: FitParams, depth=0):
    """Recursive split: a list of (ctrl, lo, hi) point-index ranges."""
    if len(pts) <= 3:
        c = np.stack([pts[0], (pts[0] + pts[-1]) / 2, pts[-1]])
        return [c]
    # splitting is decided on the closed-form seed (cheap); nlopt polishes final segments
    c = _seed(pts)
    err, k = _max_err(c, pts)
    if err <= params.tolerance or depth > 12 or len(pts) < 6:
        return [c]
    k = int(np.clip(k, 2, len(pts) - 3))
    return _fit_piece(pts[: k + 1], params, depth + 1) + _fit_piece(pts[k:], params, depth + 1)


def _smooth(pts, sigma):
    if sigma <= 0 or len(pts) < 5:
        return pts
    from scipy.ndimage import gaussian_filter1d

    closed = np.allclose(pts[0], pts[-1])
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
    idx = []
    cand = np.flatnonzero(turn > angle)
    for i in cand:  # local maxima, at least k apart
        j = i + k
        if idx and j - idx[-1] < 2 * k:
            if turn[i] > turn[idx[-1] - k]:
                idx[-1] = j
            continue
        idx.append(j)
    return [i for i in idx if 2 <= i <= n - 3]


def _merge_pass(segs, pts_list, params):
    """Merge adjacent segments when one curve lowers the energy (count penalty included).

    One left-to-right sweep: a merged segment is tried again with its next neighbour.
    """

    def e(cc, pp):
        f, ln, cv = bezier_energy(cc, pp, params)
        return f + params.lam_len * ln + params.lam_curv * cv

    energies = [e(c, p) for c, p in zip(segs, pts_list)]
    i = 0
    while i < len(segs) - 1:
        pa, pb = pts_list[i], pts_list[i + 1]
        pts = np.vstack([pa, pb[1:]])
        c = _seed(pts)
        err, _ = _max_err(c, pts)
        if err <= 2.0 * params.tolerance:  # cheap test before the energy comparison
            em = e(c, pts)
            if em <= energies[i] + energies[i + 1] + params.lam_count:
                segs[i : i + 2] = [c]
                pts_list[i : i + 2] = [pts]
                energies[i : i + 2] = [em]
                continue
        i += 1
    return segs, pts_list


def _points_of(segs, pts):
    """Split the piece's points among its segments by their end points."""
    out, start = [], 0
    for c in segs:
        d = np.linalg.norm(pts[start:] - c[2], axis=1)
        j = start + int(np.argmin(d))
        j = max(j, start + 1)
        out.append(pts[start : j + 1])
        start = j
    return out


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


def fit_path(path: TracedPath, params: FitParams = FitParams(), *,
             polish: str = "lbfgs", _pieces=None) -> tuple[np.ndarray, np.ndarray]:
    """Fit one traced path with a chain of quadratic Béziers.

    The path is smoothed (``params.smooth``) and cut at detected corners; each piece is split
    recursively at its worst point while the closed-form least-squares segment misses a point
    by more than ``params.tolerance``; adjacent segments are merged while one curve lowers the
    energy (the ``lam_count`` saving included); each final segment's control point is then
    optimised by nlopt on the full energy (``polish="lbfgs"``: gradient-based, all segments of
    the path at once; ``"bobyqa"``: derivative-free, one segment at a time; ``"none"``), and
    smooth joins are made G1.

    Returns:
        (control (K, 3, 2), radius (K, 2)) in pixels.
    """
    pts = np.asarray(path.points, dtype=np.float64)
    widths = np.asarray(path.widths, dtype=np.float64)
    if len(pts) < 2:
        return np.zeros((0, 3, 2), np.float32), np.zeros((0, 2), np.float32)
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
    pts, widths = pts[keep], widths[keep]
    if len(pts) < 2:
        return np.zeros((0, 3, 2), np.float32), np.zeros((0, 2), np.float32)
    pts = _smooth(pts, params.smooth)
    cuts = [0] + _corners(pts, params.corner_angle) + [len(pts) - 1]
    ctrls, radii = [], []
    pieces = _pieces if _pieces is not None else []
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        piece = pts[lo : hi + 1]
        if len(piece) < 2:
            continue
        segs = _fit_piece(piece, params)
        plist = _points_of(segs, piece)
        segs, plist = _merge_pass(segs, plist, params)
        if polish == "bobyqa":
            segs = [_refine_nlopt(sg, pp, params) if len(pp) > 3 else sg for sg, pp in zip(segs, plist)]
        elif polish == "lbfgs":
            segs = _polish_batch(segs, plist, params)
        elif polish == "defer":
            pieces.append((len(ctrls), segs, plist))
        if polish != "defer":
            segs = _make_g1([s.copy() for s in segs])
        wpiece = widths[lo : hi + 1]
        start = 0
        for s, pp in zip(segs, plist):
            n = len(pp)
            w0 = float(np.median(wpiece[start : start + max(2, n // 3)]))
            w1 = float(np.median(wpiece[max(start, start + n - max(2, n // 3)) : start + n]))
            start += n - 1
            ctrls.append(s)
            radii.append([max(0.5, w0 / 2), max(0.5, w1 / 2)])
    return np.asarray(ctrls, np.float32).reshape(-1, 3, 2), np.asarray(radii, np.float32).reshape(-1, 2)


def fit_paths(paths, params: FitParams = FitParams(), *, color=(0.0, 0.0, 0.0),
              polish: str = "lbfgs") -> StrokeSet:
    """Fit every path; one chain (``group``) per path. See :func:`fit_path`."""
    if polish not in ("lbfgs", "bobyqa", "none"):
        raise ValueError(f"polish must be 'lbfgs', 'bobyqa' or 'none', got {polish!r}")
    ctrls, rads, groups = [], [], []
    pieces = []  # (path index, offset in that path's segments, segs, point lists)
    for g, p in enumerate(paths):
        local: list = []
        c, r = fit_path(p, params, polish="defer" if polish == "lbfgs" else polish, _pieces=local)
        pieces += [(len(ctrls), off, sg, pl) for off, sg, pl in local]
        if len(c):
            ctrls.append(c)
            rads.append(r)
            groups.append(np.full(len(c), g, np.int64))
        else:
            ctrls.append(c)
            rads.append(r)
            groups.append(np.zeros(0, np.int64))
    if polish == "lbfgs" and pieces:
        # one L-BFGS run over every segment of every path (the energy is separable)
        all_segs = [sg for _, _, segs_, _ in pieces for sg in segs_]
        all_pts = [pp for _, _, _, pl in pieces for pp in pl]
        polished = _polish_batch(all_segs, all_pts, params)
        k = 0
        for path_i, off, segs_, _ in pieces:
            new = _make_g1([x.copy() for x in polished[k : k + len(segs_)]])
            ctrls[path_i][off : off + len(segs_)] = np.asarray(new, np.float32)
            k += len(segs_)
    if not any(len(c) for c in ctrls):
        return StrokeSet.empty()
    ctrl = np.concatenate(ctrls)
    n = len(ctrl)
    return StrokeSet(ctrl, np.concatenate(rads), np.ones((n, 2), np.float32),
                     np.tile(np.asarray(color, np.float32), (n, 1)), np.concatenate(groups))
