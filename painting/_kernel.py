"""Fused CPU kernel (numba) for :func:`painting.paint_guidance`: the same canvas, guidance loss
and gradients as the torch formulation, in one pass over the pixels instead of ~150 tensor
operations over every (stroke, pixel) pair.

Per pixel, the strokes whose bounding box (radius plus ``reach`` softness widths) contains it
are visited in order; each gets the closed-form closest curve parameter t*, one Newton step
(as the torch version), its coverage ``a = o(t) sigmoid((r(t) - d) / softness)`` and the paint
recurrence ``V = V (1 - a) + a rgb``. The guidance loss weights each value of V by the number
of chosen intermediate canvases that show it. The backward pass walks the same list in reverse
(adjoint of the recurrence), and the coverage gradient uses ``dt*/dtheta = -F_theta / F_t``
(implicit function theorem on ``F(t) = (B(t) - p) . B'(t)``), like the torch version.

Pixels are split into as many row-interleaved chunks as numba has threads; each chunk has its
own gradient buffer, summed at the end, so results do not depend on scheduling.

Only imported when numba is installed; :func:`painting.paint_guidance` falls back to torch.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch
from numba import njit, prange

__all__ = ["fused_paint_guidance"]

_TILE = 8


@njit(cache=True, fastmath=False)
def _cbrt(x):
    if x >= 0:
        return x ** (1.0 / 3.0)
    return -((-x) ** (1.0 / 3.0))


@njit(cache=True)
def _closest_t(x0, y0, x1, y1, x2, y2, px, py):
    """Closest t in [0, 1] (the same candidates as vectorize.bezier.closest_t_torch)."""
    ax, ay = x1 - x0, y1 - y0
    bx, by = x2 - 2 * x1 + x0, y2 - 2 * y1 + y0
    mx, my = x0 - px, y0 - py
    a = bx * bx + by * by
    b = 3 * (ax * bx + ay * by)
    c = 2 * (ax * ax + ay * ay) + (mx * bx + my * by)
    d = mx * ax + my * ay
    cands = np.empty(5)
    eps = 1e-9
    if abs(a) <= eps:
        lin = -d / (c if abs(c) > eps else 1.0)
        cands[0] = lin
        cands[1] = lin
        cands[2] = lin
    else:
        bn, cn, dn = b / a, c / a, d / a
        p = cn - bn * bn / 3
        q = 2 * bn ** 3 / 27 - bn * cn / 3 + dn
        disc = (q / 2) ** 2 + (p / 3) ** 3
        shift = -bn / 3
        if disc < 0:
            mp = max(-p / 3, 1e-30)
            rr = 2 * math.sqrt(mp)
            arg = 3 * q / (2 * min(p, -1e-30)) * math.sqrt(1 / mp)
            arg = min(1.0, max(-1.0, arg))
            phi = math.acos(arg) / 3
            for k in range(3):
                cands[k] = rr * math.cos(phi - 2 * math.pi * k / 3) + shift
        else:
            sq = math.sqrt(disc)
            r1 = _cbrt(-q / 2 + sq) + _cbrt(-q / 2 - sq) + shift
            cands[0] = r1
            cands[1] = r1
            cands[2] = r1
    cands[3] = 0.0
    cands[4] = 1.0
    best, bt = 1e300, 0.0
    for k in range(5):
        t = cands[k]
        if t != t:  # nan
            t = 0.0
        t = min(1.0, max(0.0, t))
        u = 1 - t
        qx = u * u * x0 + 2 * u * t * x1 + t * t * x2 - px
        qy = u * u * y0 + 2 * u * t * y1 + t * t * y2 - py
        dd = qx * qx + qy * qy
        if dd < best:
            best, bt = dd, t
    return bt


@njit(cache=True)
def _bin_strokes(lo, hi, H, W, tile):
    """CSR lists (start (ntiles + 1), strokes) of the strokes whose box touches each tile."""
    n = lo.shape[0]
    ty, tx = (H + tile - 1) // tile, (W + tile - 1) // tile
    box = np.full((n, 4), -1, np.int64)  # tile x0, x1, y0, y1 (clamped before int: huge radii); -1: off
    counts = np.zeros(ty * tx + 1, np.int64)
    for s in range(n):
        if hi[s, 0] < 0 or hi[s, 1] < 0 or lo[s, 0] > W or lo[s, 1] > H:
            continue
        box[s, 0] = int(math.floor(min(tx - 1.0, max(0.0, lo[s, 0] / tile))))
        box[s, 1] = int(math.floor(min(tx - 1.0, max(0.0, hi[s, 0] / tile))))
        box[s, 2] = int(math.floor(min(ty - 1.0, max(0.0, lo[s, 1] / tile))))
        box[s, 3] = int(math.floor(min(ty - 1.0, max(0.0, hi[s, 1] / tile))))
        for yy in range(box[s, 2], box[s, 3] + 1):
            for xx in range(box[s, 0], box[s, 1] + 1):
                counts[yy * tx + xx + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    lst = np.empty(start[-1], np.int64)
    for s in range(n):  # ascending stroke order within each tile
        if box[s, 0] < 0:
            continue
        for yy in range(box[s, 2], box[s, 3] + 1):
            for xx in range(box[s, 0], box[s, 1] + 1):
                k = yy * tx + xx
                lst[fill[k]] = s
                fill[k] += 1
    return start, lst


@njit(cache=True)
def _q(x0, y0, x1, y1, x2, y2, t, px, py):
    """B(t) - p."""
    u = 1 - t
    return u * u * x0 + 2 * u * t * x1 + t * t * x2 - px, u * u * y0 + 2 * u * t * y1 + t * t * y2 - py


@njit(cache=True)
def _newton(x0, y0, x1, y1, x2, y2, t0, q0x, q0y):
    """One Newton step on F(t) = (B(t) - p) . B'(t) from t0 (as the torch version): the new t,
    whether t0 is interior, B'(t0) and F_t(t0)."""
    bx, by = x2 - 2 * x1 + x0, y2 - 2 * y1 + y0
    d1x, d1y = 2 * (x1 - x0 + t0 * bx), 2 * (y1 - y0 + t0 * by)
    F = q0x * d1x + q0y * d1y
    Ft = d1x * d1x + d1y * d1y + 2 * (q0x * bx + q0y * by)
    interior = t0 > 1e-6 and t0 < 1 - 1e-6 and Ft > 1e-9
    return (t0 - F / Ft if interior else t0), interior, d1x, d1y, Ft


@njit(cache=True)
def _pixel_strokes(ctrl, rad, op, lo, hi, start, lst, tile, tx, x, y, soft, reach, sid, aa, tt):
    """Strokes covering pixel (x, y) in order: fills sid, a, t; returns how many."""
    px, py = x + 0.5, y + 0.5
    k = (y // tile) * tx + (x // tile)
    m = 0
    for j in range(start[k], start[k + 1]):
        s = lst[j]
        if px < lo[s, 0] or px > hi[s, 0] or py < lo[s, 1] or py > hi[s, 1]:
            continue
        x0, y0, x1, y1, x2, y2 = ctrl[s, 0, 0], ctrl[s, 0, 1], ctrl[s, 1, 0], ctrl[s, 1, 1], ctrl[s, 2, 0], ctrl[s, 2, 1]
        t0 = _closest_t(x0, y0, x1, y1, x2, y2, px, py)
        q0x, q0y = _q(x0, y0, x1, y1, x2, y2, t0, px, py)
        if rad[s, 0] * (1 - t0) + rad[s, 1] * t0 - math.sqrt(q0x * q0x + q0y * q0y) <= -reach * soft:
            continue
        t = _newton(x0, y0, x1, y1, x2, y2, t0, q0x, q0y)[0]
        u = 1 - t
        qx, qy = _q(x0, y0, x1, y1, x2, y2, t, px, py)
        dist = math.sqrt(qx * qx + qy * qy + 1e-8)
        r = rad[s, 0] * u + rad[s, 1] * t
        o = op[s, 0] * u + op[s, 1] * t
        sid[m] = s
        aa[m] = o / (1 + math.exp(-(r - dist) / soft))
        tt[m] = t0
        m += 1
    return m


@njit(cache=True)
def _coverage_grad(ctrl, rad, op, s, t0, px, py, soft, ga, gctrl, grad, gop):
    """Add ga * d(coverage)/d(theta) of stroke s at pixel (px, py) to the gradient buffers."""
    x0, y0, x1, y1, x2, y2 = ctrl[s, 0, 0], ctrl[s, 0, 1], ctrl[s, 1, 0], ctrl[s, 1, 1], ctrl[s, 2, 0], ctrl[s, 2, 1]
    q0x, q0y = _q(x0, y0, x1, y1, x2, y2, t0, px, py)
    t, interior, d1x, d1y, Ft = _newton(x0, y0, x1, y1, x2, y2, t0, q0x, q0y)
    u, u0 = 1 - t, 1 - t0
    qx, qy = _q(x0, y0, x1, y1, x2, y2, t, px, py)
    dist = math.sqrt(qx * qx + qy * qy + 1e-8)
    r = rad[s, 0] * u + rad[s, 1] * t
    o = op[s, 0] * u + op[s, 1] * t
    sg = 1 / (1 + math.exp(-(r - dist) / soft))
    gu = ga * o * sg * (1 - sg) / soft  # d loss / d (r - dist)
    go = ga * sg  # d loss / d o
    gop[s, 0] += go * u
    gop[s, 1] += go * t
    grad[s, 0] += gu * u
    grad[s, 1] += gu * t
    # distance at fixed t: d dist / d P_i = w_i(t) q / dist
    w0, w1, w2 = u * u, 2 * u * t, t * t
    ex, ey = -gu * qx / dist, -gu * qy / dist
    gctrl[s, 0, 0] += ex * w0
    gctrl[s, 0, 1] += ey * w0
    gctrl[s, 1, 0] += ex * w1
    gctrl[s, 1, 1] += ey * w1
    gctrl[s, 2, 0] += ex * w2
    gctrl[s, 2, 1] += ey * w2
    if interior:
        # through t = t0 - F / Ft: dt/dP_i = -(w_i(t0) B'(t0) + c_i q0) / Ft, c = (-2 u0, 2 (1 - 2 t0), 2 t0)
        bx, by = x2 - 2 * x1 + x0, y2 - 2 * y1 + y0
        dbx, dby = 2 * (x1 - x0 + t * bx), 2 * (y1 - y0 + t * by)
        gt = go * (op[s, 1] - op[s, 0]) + gu * ((rad[s, 1] - rad[s, 0]) - (qx * dbx + qy * dby) / dist)
        k = -gt / Ft
        v0, v1, v2 = u0 * u0, 2 * u0 * t0, t0 * t0
        c0, c1, c2 = -2 * u0, 2 * (1 - 2 * t0), 2 * t0
        gctrl[s, 0, 0] += k * (v0 * d1x + c0 * q0x)
        gctrl[s, 0, 1] += k * (v0 * d1y + c0 * q0y)
        gctrl[s, 1, 0] += k * (v1 * d1x + c1 * q0x)
        gctrl[s, 1, 1] += k * (v1 * d1y + c1 * q0y)
        gctrl[s, 2, 0] += k * (v2 * d1x + c2 * q0x)
        gctrl[s, 2, 1] += k * (v2 * d1y + c2 * q0y)


@njit(cache=True, parallel=True)
def _kernel(ctrl, rad, op, col, tgt, bg, cnt_le, soft, reach, start, lst, lo, hi, tile, lmax,
            want_grad, gscale, gcanvas, nchunks):
    """Canvas (3, H, W), loss sum, and (if want_grad) gradients of
    ``gscale * loss_sum + sum(gcanvas * canvas)``."""
    n = ctrl.shape[0]
    H, W = tgt.shape[1], tgt.shape[2]
    tx = (W + tile - 1) // tile
    canvas = np.empty((3, H, W))
    losses = np.zeros(nchunks)
    G_ctrl = np.zeros((nchunks, n, 3, 2))
    G_rad = np.zeros((nchunks, n, 2))
    G_op = np.zeros((nchunks, n, 2))
    G_col = np.zeros((nchunks, n, 3))
    use_gc = gcanvas.shape[0] == 3
    for c in prange(nchunks):
        sid = np.empty(lmax, np.int64)
        aa = np.empty(lmax)
        tt = np.empty(lmax)
        V = np.empty((lmax + 1, 3))
        dur = np.empty(lmax)
        gctrl, grad, gop, gcol = G_ctrl[c], G_rad[c], G_op[c], G_col[c]
        acc = 0.0
        for y in range(c, H, nchunks):
            for x in range(W):
                m = _pixel_strokes(ctrl, rad, op, lo, hi, start, lst, tile, tx, x, y, soft, reach, sid, aa, tt)
                T0, T1, T2 = tgt[0, y, x], tgt[1, y, x], tgt[2, y, x]
                V[0, 0], V[0, 1], V[0, 2] = bg[0, y, x], bg[1, y, x], bg[2, y, x]
                first = sid[0] if m > 0 else n
                acc += cnt_le[first] * (abs(T0 - V[0, 0]) + abs(T1 - V[0, 1]) + abs(T2 - V[0, 2]))
                for k in range(m):
                    a = aa[k]
                    s = sid[k]
                    for ch in range(3):
                        V[k + 1, ch] = V[k, ch] * (1 - a) + a * col[s, ch]
                    nxt = sid[k + 1] if k + 1 < m else n
                    dur[k] = cnt_le[nxt] - cnt_le[s]
                    acc += dur[k] * (abs(T0 - V[k + 1, 0]) + abs(T1 - V[k + 1, 1]) + abs(T2 - V[k + 1, 2]))
                for ch in range(3):
                    canvas[ch, y, x] = V[m, ch]
                if not want_grad or m == 0:
                    continue
                # adjoint of the recurrence, last stroke first
                g0 = gcanvas[0, y, x] if use_gc else 0.0
                g1 = gcanvas[1, y, x] if use_gc else 0.0
                g2 = gcanvas[2, y, x] if use_gc else 0.0
                for k in range(m - 1, -1, -1):
                    w = gscale * dur[k]
                    g0 += w * np.sign(V[k + 1, 0] - T0)
                    g1 += w * np.sign(V[k + 1, 1] - T1)
                    g2 += w * np.sign(V[k + 1, 2] - T2)
                    s, a = sid[k], aa[k]
                    gcol[s, 0] += g0 * a
                    gcol[s, 1] += g1 * a
                    gcol[s, 2] += g2 * a
                    ga = g0 * (col[s, 0] - V[k, 0]) + g1 * (col[s, 1] - V[k, 1]) + g2 * (col[s, 2] - V[k, 2])
                    _coverage_grad(ctrl, rad, op, s, tt[k], x + 0.5, y + 0.5, soft, ga, gctrl, grad, gop)
                    g0 *= 1 - a
                    g1 *= 1 - a
                    g2 *= 1 - a
        losses[c] = acc
    gc, gr, go, gk = G_ctrl[0].copy(), G_rad[0].copy(), G_op[0].copy(), G_col[0].copy()
    for c in range(1, nchunks):
        gc += G_ctrl[c]
        gr += G_rad[c]
        go += G_op[c]
        gk += G_col[c]
    return canvas, losses.sum(), gc, gr, go, gk


def _on_numba_threads(fn, nchunks, *args):
    """``fn(*args, nchunks)`` on ``nchunks`` numba threads, leaving torch's thread count as it
    was: numba's OpenMP threading layer shares the process's OpenMP runtime with torch, and
    setting its thread count (or starting its pool) resets the count torch reads, so a process
    that asked torch for 1 thread went on with one per core (badly oversubscribed beside
    another job: a textured render after a painting took 68 s instead of 3.7 s)."""
    keep = torch.get_num_threads()
    try:
        numba.set_num_threads(nchunks)
        return fn(*args, nchunks)
    finally:
        if torch.get_num_threads() != keep:
            torch.set_num_threads(keep)


def _run_kernel(nchunks, *args):
    """:func:`_kernel` on ``nchunks`` numba threads (see :func:`_on_numba_threads`)."""
    return _on_numba_threads(_kernel, nchunks, *args)


def _chunks(H):
    """Row chunks of an H-row canvas: as many as torch may use threads (numba's pool is capped
    to the same number)."""
    return max(1, min(torch.get_num_threads(), numba.config.NUMBA_NUM_THREADS, H))


def _prepare(ctrl, rad, soft, reach, H, W, tile):
    pad = rad.max(axis=1) + reach * soft
    lo = ctrl.min(axis=1) - pad[:, None]
    hi = ctrl.max(axis=1) + pad[:, None]
    start, lst = _bin_strokes(lo, hi, H, W, tile)
    lmax = int(np.diff(start).max()) if len(start) > 1 else 0
    return lo, hi, start, lst, max(lmax, 1)


class _FusedGuidance(torch.autograd.Function):
    @staticmethod
    def forward(ctx, control, radius, opacity, color, target, bg, cnt_le, M, softness, reach):
        ctx.set_materialize_grads(False)
        dt = control.dtype
        c = control.detach().cpu().double().numpy()
        r = radius.detach().cpu().double().numpy()
        o = opacity.detach().cpu().double().numpy()
        k = color.detach().cpu().double().numpy()
        H, W = target.shape[-2:]
        tg = target.detach().reshape(3, H, W).cpu().double().numpy()
        b = bg.detach().reshape(3, H, W).cpu().double().numpy()
        lo, hi, start, lst, lmax = _prepare(c, r, softness, reach, H, W, _TILE)
        nchunks = _chunks(H)
        norm = 1.0 / (M * 3 * H * W)
        want = any(ctx.needs_input_grad[:4])
        canvas, loss, gc, gr, go, gk = _run_kernel(nchunks, c, r, o, k, tg, b, cnt_le, softness, reach, start,
                                                   lst, lo, hi, _TILE, lmax, want, norm, np.zeros((0, 1, 1)))
        ctx.args = (c, r, o, k, tg, b, cnt_le, softness, reach, start, lst, lo, hi, lmax, norm, nchunks)
        ctx.grads = (gc, gr, go, gk)
        ctx.dtype, ctx.device = dt, control.device
        out = torch.from_numpy(canvas).to(control.device, dt)[None]
        return out, torch.tensor(loss * norm, dtype=dt, device=control.device)

    @staticmethod
    def backward(ctx, g_canvas, g_loss):
        if torch.is_grad_enabled():  # create_graph=True: these gradients cannot be differentiated
            raise RuntimeError("the numba paint kernel is differentiable once; for higher-order "
                               "gradients use paint_guidance(..., backend='torch')")
        gl = 0.0 if g_loss is None else float(g_loss)
        if g_canvas is None:
            grads = [g * gl for g in ctx.grads]
        else:  # the final canvas feeds another loss: run the adjoint again with its gradient
            (c, r, o, k, tg, b, cnt_le, softness, reach, start, lst, lo, hi, lmax, norm, nchunks) = ctx.args
            gcv = g_canvas.detach().reshape(3, tg.shape[1], tg.shape[2]).cpu().double().numpy()
            _, _, *grads = _run_kernel(nchunks, c, r, o, k, tg, b, cnt_le, softness, reach, start, lst, lo, hi,
                                       _TILE, lmax, True, norm * gl, np.ascontiguousarray(gcv))
        out = [torch.from_numpy(np.ascontiguousarray(g)).to(ctx.device, ctx.dtype) for g in grads]
        return (*out, None, None, None, None, None, None)


def fused_paint_guidance(control, radius, opacity, color, target, bg, ck, softness, reach):
    """Canvas (1, 3, H, W) and guidance loss; ``bg`` (3, H*W), ``ck`` the chosen canvases."""
    n = control.shape[0]
    cnt_le = np.zeros(n + 1, np.float64)  # number of chosen canvases t <= i
    ckn = ck.cpu().numpy()
    np.add.at(cnt_le, ckn, 1)
    cnt_le = np.cumsum(cnt_le)
    return _FusedGuidance.apply(control, radius, opacity, color, target, bg, cnt_le, int(ckn.size),
                                float(softness), float(reach))


@njit(cache=True, parallel=True)
def _normal_kernel(ctrl, rad, op, tgt, bg, soft, reach, start, lst, lo, hi, tile, lmax, nchunks):
    """The normal equations of the final canvas' squared error in the stroke colours: G (n, n)
    = W^T W and B (n, 3) = W^T (target - w0 bg), with W[p, k] = a_k(p) prod_{j > k} (1 - a_j(p))
    (see :mod:`painting._colours`); the same coverages as :func:`_kernel`, and the same
    row-interleaved chunks (one buffer each, summed in order)."""
    n = ctrl.shape[0]
    H, W = tgt.shape[1], tgt.shape[2]
    tx = (W + tile - 1) // tile
    Gs = np.zeros((nchunks, n, n))
    Bs = np.zeros((nchunks, n, 3))
    for c in prange(nchunks):
        G, B = Gs[c], Bs[c]
        sid = np.empty(lmax, np.int64)
        aa = np.empty(lmax)
        tt = np.empty(lmax)
        w = np.empty(lmax)
        for y in range(c, H, nchunks):
            for x in range(W):
                m = _pixel_strokes(ctrl, rad, op, lo, hi, start, lst, tile, tx, x, y, soft, reach, sid, aa, tt)
                if m == 0:
                    continue
                through = 1.0  # prod of (1 - a) of the strokes laid after depth k
                for k in range(m - 1, -1, -1):
                    w[k] = aa[k] * through
                    through *= 1 - aa[k]
                r0 = tgt[0, y, x] - through * bg[0, y, x]
                r1 = tgt[1, y, x] - through * bg[1, y, x]
                r2 = tgt[2, y, x] - through * bg[2, y, x]
                for i in range(m):
                    si, wi = sid[i], w[i]
                    B[si, 0] += wi * r0
                    B[si, 1] += wi * r1
                    B[si, 2] += wi * r2
                    for j in range(m):
                        G[si, sid[j]] += wi * w[j]
    G, B = Gs[0].copy(), Bs[0].copy()
    for c in range(1, nchunks):
        G += Gs[c]
        B += Bs[c]
    return G, B


def normal_equations(control, radius, opacity, target, bg, softness, reach):
    """(G (n, n), B (n, 3)) numpy of :func:`_normal_kernel` for torch strokes in pixels,
    ``target`` and ``bg`` (3, H, W); on as many numba threads as torch may use (torch's
    thread count is left as it was, see :func:`_on_numba_threads`)."""
    c = control.detach().cpu().double().numpy()
    r = radius.detach().cpu().double().numpy()
    o = opacity.detach().cpu().double().numpy()
    tg = np.ascontiguousarray(target.detach().cpu().double().numpy())
    b = np.ascontiguousarray(bg.detach().cpu().double().numpy())
    H = tg.shape[1]
    lo, hi, start, lst, lmax = _prepare(c, r, softness, reach, H, tg.shape[2], _TILE)
    return _on_numba_threads(_normal_kernel, _chunks(H), c, r, o, tg, b, float(softness), float(reach), start,
                             lst, lo, hi, _TILE, lmax)
