"""Soft SDF rasterizer of quadratic Bézier strokes (torch; CPU or CUDA).

Coverage of pixel p by stroke s is ``c = o_s(t*) sigmoid((r_s(t*) - d(p, B_s)) / softness)``
with ``d`` the exact distance from p to the curve and ``t*`` the closest curve parameter.
``t*`` is found without gradient from the closed-form roots of the cubic
``(B(t) - p) . B'(t) = 0`` (checked against t = 0 and 1); the distance is then computed
with autograd at fixed ``t*``, which by the envelope theorem is the exact gradient.
"""

from __future__ import annotations

import functools
import math

import torch
from torch import nn

__all__ = ["closest_t", "bezier_points", "rasterize", "rasterize_dense", "Rasterizer", "paint_guidance"]


def bezier_points(control: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    """B(t) for control (..., 3, 2) and t (...) -> (..., 2)."""
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    t = t[..., None]
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t**2 * p2


def _cbrt(x):
    return torch.sign(x) * torch.abs(x).pow(1.0 / 3.0)


@torch.no_grad()
def closest_t(control: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """Closest parameter t* in [0, 1] on each curve for each point, by the closed-form cubic.

    Args:
        control: (..., 3, 2) control points.
        points: (..., 2) query points, broadcastable against ``control[..., 0, :]``.

    Returns:
        (...) t* without gradient.
    """
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    A = p1 - p0
    Bv = p2 - 2 * p1 + p0
    m = p0 - points
    a = (Bv * Bv).sum(-1)
    b = 3 * (A * Bv).sum(-1)
    c = 2 * (A * A).sum(-1) + (m * Bv).sum(-1)
    d = (m * A).sum(-1)
    a, b, c, d = torch.broadcast_tensors(a, b, c, d)
    eps = 1e-9
    safe_a = torch.where(a.abs() > eps, a, torch.ones_like(a))
    bn, cn, dn = b / safe_a, c / safe_a, d / safe_a
    p = cn - bn * bn / 3
    q = 2 * bn**3 / 27 - bn * cn / 3 + dn
    disc = (q / 2) ** 2 + (p / 3) ** 3
    shift = -bn / 3
    # one real root
    sq = torch.sqrt(disc.clamp(min=0))
    r1 = _cbrt(-q / 2 + sq) + _cbrt(-q / 2 - sq) + shift
    # three real roots (trigonometric form)
    mp = (-p / 3).clamp(min=1e-30)
    rr = 2 * torch.sqrt(mp)
    arg = (3 * q / (2 * p.clamp(max=-1e-30)) * torch.sqrt(1 / mp)).clamp(-1, 1)
    phi = torch.acos(arg) / 3
    t3 = [rr * torch.cos(phi - 2 * math.pi * k / 3) + shift for k in range(3)]
    three = disc < 0
    cands = [torch.where(three, t3[0], r1), torch.where(three, t3[1], r1), torch.where(three, t3[2], r1)]
    # degenerate (straight, uniformly parametrised) curve: c t + d = 0
    lin = -d / torch.where(c.abs() > eps, c, torch.ones_like(c))
    deg = a.abs() <= eps
    cands = [torch.where(deg, lin, x) for x in cands]
    cands += [torch.zeros_like(a), torch.ones_like(a)]
    ts = torch.stack([torch.nan_to_num(x, nan=0.0).clamp(0, 1) for x in cands], -1)  # (..., 5)
    pts = bezier_points(control[..., None, :, :], ts)
    dist = ((pts - points[..., None, :]) ** 2).sum(-1)
    best = dist.argmin(-1, keepdim=True)
    return ts.gather(-1, best)[..., 0]


def _coverage(control, radius, opacity, pix, softness, t0=None):
    """Coverage (...,) of pixel centres ``pix`` (..., 2) by strokes broadcast against them.

    ``t*`` is found without gradient; one Newton step on ``F(t) = (B(t) - p) . B'(t)`` taken
    *with* gradient leaves its value at the root but gives ``dt*/dtheta = -F_theta / F_t``
    (implicit function theorem), which the radius and opacity at ``t*`` need. The distance
    itself needs no such term (envelope theorem).
    """
    if t0 is None:
        t0 = closest_t(control, pix)
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    A = p1 - p0
    Bv = p2 - 2 * p1 + p0
    q = bezier_points(control, t0) - pix
    d1 = 2 * (A + t0[..., None] * Bv)
    F = (q * d1).sum(-1)
    Ft = (d1 * d1).sum(-1) + 2 * (q * Bv).sum(-1)
    interior = (t0 > 1e-6) & (t0 < 1 - 1e-6) & (Ft > 1e-9)
    t = torch.where(interior, t0 - F / torch.where(interior, Ft, torch.ones_like(Ft)), t0)
    diff = bezier_points(control, t) - pix
    dist = torch.sqrt((diff * diff).sum(-1) + 1e-8)
    r = radius[..., 0] * (1 - t) + radius[..., 1] * t
    o = opacity[..., 0] * (1 - t) + opacity[..., 1] * t
    return o * torch.sigmoid((r - dist) / softness)


def _check(control, radius, opacity, color, height, width, softness, mode):
    if control.ndim != 3 or control.shape[1:] != (3, 2):
        raise ValueError(f"control must have shape (N, 3, 2), got {tuple(control.shape)}")
    n = control.shape[0]
    if radius.shape != (n, 2) or opacity.shape != (n, 2):
        raise ValueError(f"radius and opacity must have shape ({n}, 2), got "
                         f"{tuple(radius.shape)} and {tuple(opacity.shape)}")
    if color is not None and color.shape != (n, 3):
        raise ValueError(f"color must have shape ({n}, 3), got {tuple(color.shape)}")
    if not (isinstance(height, int) and isinstance(width, int)) or height < 1 or width < 1:
        raise ValueError(f"height and width must be positive integers, got {height!r}, {width!r}")
    if not softness > 0:
        raise ValueError(f"softness must be > 0, got {softness!r}")
    if mode not in ("ink", "paint"):
        raise ValueError(f"mode must be 'ink' or 'paint', got {mode!r}")


def _pixel_grid(height, width, device, dtype):
    ys, xs = torch.meshgrid(torch.arange(height, device=device, dtype=dtype) + 0.5,
                            torch.arange(width, device=device, dtype=dtype) + 0.5, indexing="ij")
    return torch.stack([xs, ys], -1)  # (H, W, 2)


def rasterize_dense(control, radius, opacity, height: int, width: int, *, color=None,
                    softness: float = 0.5, mode: str = "ink", background=None,
                    return_all: bool = False):
    """Reference rasterizer: every stroke evaluated at every pixel (no culling).

    Same arguments and result as :func:`rasterize`; ``return_all`` (paint mode) also returns
    every intermediate canvas C_1..C_N as (N, 3, H, W).
    """
    _check(control, radius, opacity, color, height, width, softness, mode)
    n = control.shape[0]
    pix = _pixel_grid(height, width, control.device, control.dtype).reshape(1, -1, 2)
    if n == 0:
        cov = torch.zeros(0, height * width, device=control.device, dtype=control.dtype)
    else:
        cov = _coverage(control[:, None], radius[:, None], opacity[:, None], pix, softness)
    if mode == "ink":
        ink = 1 - torch.prod(1 - cov, dim=0)
        return ink.reshape(1, 1, height, width)
    canvas = _background(background, height, width, control)
    frames = []
    for s in range(n):
        a = cov[s].reshape(1, 1, height, width)
        canvas = canvas * (1 - a) + a * color[s].view(1, 3, 1, 1)
        if return_all:
            frames.append(canvas[0])
    if return_all:
        return canvas, (torch.stack(frames) if frames else canvas.new_zeros(0, 3, height, width))
    return canvas


def _background(background, height, width, like):
    if background is None:
        return torch.ones(1, 3, height, width, device=like.device, dtype=like.dtype)
    bg = torch.as_tensor(background, device=like.device, dtype=like.dtype)
    if bg.ndim == 1:
        bg = bg.view(1, 3, 1, 1).expand(1, 3, height, width)
    elif bg.ndim == 3:
        bg = bg[None]
    return bg


def _tile_pairs(control, radius, height, width, tile, softness, reach):
    """(stroke index, tile y, tile x) for every tile a stroke's bounding box touches."""
    with torch.no_grad():
        pad = radius.max(dim=1).values + reach * softness
        lo = control.min(dim=1).values - pad[:, None]
        hi = control.max(dim=1).values + pad[:, None]
        ty, tx = (height + tile - 1) // tile, (width + tile - 1) // tile
        x0 = (lo[:, 0] / tile).floor().clamp(0, tx - 1).long()
        x1 = (hi[:, 0] / tile).floor().clamp(0, tx - 1).long()
        y0 = (lo[:, 1] / tile).floor().clamp(0, ty - 1).long()
        y1 = (hi[:, 1] / tile).floor().clamp(0, ty - 1).long()
        visible = (hi[:, 0] >= 0) & (hi[:, 1] >= 0) & (lo[:, 0] <= width) & (lo[:, 1] <= height)
        nx = (x1 - x0 + 1) * visible
        ny = (y1 - y0 + 1) * visible
        cnt = nx * ny
        sidx = torch.repeat_interleave(torch.arange(control.shape[0], device=control.device), cnt)
        start = torch.cumsum(cnt, 0) - cnt
        local = torch.arange(int(cnt.sum()), device=control.device) - start[sidx]
        py = y0[sidx] + local // nx[sidx].clamp(min=1)
        px = x0[sidx] + local % nx[sidx].clamp(min=1)
    return sidx, py, px


def _near_pairs(control, radius, height, width, tile, softness, reach):
    """Flat (pixel y, pixel x, stroke, pixel centre, closest t) for every in-canvas pixel within
    ``reach`` softness widths of a stroke's outline: the tiles its bounding box touches, then an
    exact distance cull (about half of the bounding-box pixels are farther)."""
    dt = control.dtype
    sidx, py, px = _tile_pairs(control, radius, height, width, tile, softness, reach)
    off = torch.arange(tile, device=control.device)
    oy, ox = torch.meshgrid(off, off, indexing="ij")
    gy = (py[:, None] * tile + oy.reshape(1, -1)).reshape(-1)
    gx = (px[:, None] * tile + ox.reshape(1, -1)).reshape(-1)
    s_of = sidx[:, None].expand(-1, tile * tile).reshape(-1)
    inside = torch.nonzero((gy < height) & (gx < width)).reshape(-1)
    gy, gx, s_of = gy[inside], gx[inside], s_of[inside]
    pix = torch.stack([gx.to(dt) + 0.5, gy.to(dt) + 0.5], -1)
    with torch.no_grad():
        cs = control[s_of]
        t0 = closest_t(cs, pix)
        d = (bezier_points(cs, t0) - pix).norm(dim=-1)
        rs = radius[s_of]
        near = torch.nonzero(rs[:, 0] * (1 - t0) + rs[:, 1] * t0 - d > -reach * softness).reshape(-1)
    return gy[near], gx[near], s_of[near], pix[near], t0[near]


def rasterize(control, radius, opacity, height: int, width: int, *, color=None,
              softness: float = 0.5, mode: str = "ink", background=None, tile: int = 8,
              reach: float = 8.0):
    """Rasterize N quadratic Bézier strokes with soft SDF coverage and bounding-box culling.

    Only the pixels within ``reach`` softness widths of a stroke's outline are evaluated (found
    through the ``tile`` x ``tile`` pixel tiles that its bounding box touches, then by exact
    distance), so the cost follows the strokes' area, not N x H x W. Beyond ``reach`` a
    stroke's coverage is below ``sigmoid(-reach)`` (0.03% at the default 8) and is dropped.

    Args:
        control: (N, 3, 2) control points in pixels.
        radius: (N, 2) radius at t = 0 and t = 1, pixels.
        opacity: (N, 2) opacity at t = 0 and t = 1.
        height, width: canvas size in pixels.
        color: (N, 3) RGB in [0, 1] (paint mode).
        softness: width of the sigmoid edge, pixels.
        mode: ``"ink"``: ``S = 1 - prod_s (1 - c_s)``, returns (1, 1, H, W) ink in [0, 1];
            ``"paint"``: strokes laid in order, ``C_t = C_{t-1} (1 - c_t) + c_t rgb_t``
            over ``background`` (default white), returns (1, 3, H, W).

    All tensors follow the device and dtype of ``control``. Differentiable with respect
    to control, radius, opacity and colour.

    Example:
        >>> import torch
        >>> from vectorize import rasterize
        >>> ctrl = torch.tensor([[[4.0, 16.0], [16.0, 4.0], [28.0, 16.0]]])
        >>> ink = rasterize(ctrl, torch.full((1, 2), 2.0), torch.ones(1, 2), 32, 32)
        >>> ink.shape, bool(ink[0, 0, 10, 16] > 0.9), bool(ink[0, 0, 30, 2] < 0.01)
        (torch.Size([1, 1, 32, 32]), True, True)
    """
    _check(control, radius, opacity, color, height, width, softness, mode)
    dev, dt = control.device, control.dtype
    n = control.shape[0]
    gy, gx, sidx, pix, t0 = _near_pairs(control, radius, height, width, tile, softness, reach)
    if sidx.numel() == 0:  # no strokes, or none on the canvas
        if mode == "ink":
            return torch.zeros(1, 1, height, width, device=dev, dtype=dt)
        return _background(background, height, width, control).clone()
    cov = _coverage(control[sidx], radius[sidx], opacity[sidx], pix, softness, t0=t0)
    flat = gy * width + gx
    logt = torch.log1p(-cov.clamp(max=1 - 1e-6))
    total = torch.zeros(height * width, device=dev, dtype=dt).index_add(0, flat, logt)
    if mode == "ink":
        return (1 - torch.exp(total)).reshape(1, 1, height, width)
    # paint: C_N = C_0 prod_s (1 - a_s) + sum_s a_s rgb_s prod_{s' > s} (1 - a_s')
    order = torch.argsort(flat * n + sidx)
    fs, ls = flat[order], logt[order]
    csum = torch.cumsum(ls, 0)
    # inclusive prefix within each pixel's run = csum - csum just before the run starts
    first = torch.ones_like(fs, dtype=torch.bool)
    first[1:] = fs[1:] != fs[:-1]
    run_start = torch.cummax(torch.where(first, torch.arange(fs.numel(), device=dev),
                                         torch.zeros_like(fs)), 0).values
    before = torch.where(run_start > 0, csum[(run_start - 1).clamp(min=0)], torch.zeros_like(csum))
    incl = csum - before
    suffix_excl = total[fs] - incl  # sum of log(1 - a) over later strokes at this pixel
    w = cov[order] * torch.exp(suffix_excl)
    rgb = color[sidx[order]]
    contrib = torch.zeros(height * width, 3, device=dev, dtype=dt).index_add(0, fs, w[:, None] * rgb)
    bg = _background(background, height, width, control)
    keep = torch.exp(total).reshape(1, 1, height, width)
    return bg * keep + contrib.t().reshape(1, 3, height, width)


class Rasterizer(nn.Module):
    """Module form of :func:`rasterize`; stores the canvas size and options."""

    def __init__(self, height: int, width: int, *, softness: float = 0.5, mode: str = "ink",
                 tile: int = 8) -> None:
        super().__init__()
        self.height, self.width, self.softness, self.mode, self.tile = height, width, softness, mode, tile

    def forward(self, control, radius, opacity, color=None, background=None):
        return rasterize(control, radius, opacity, self.height, self.width, color=color,
                         softness=self.softness, mode=self.mode, background=background,
                         tile=self.tile)

    def extra_repr(self) -> str:
        return f"{self.height}x{self.width}, softness={self.softness}, mode={self.mode!r}"


@functools.cache
def _numba_available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def paint_guidance(control, radius, opacity, color, target, *, every: int = 1, softness: float = 0.5,
                   background=None, tile: int = 8, reach: float = 8.0, backend: str = "auto"):
    """Final paint canvas C_T and the guidance loss ``mean_t L1(target, C_t)`` over the
    intermediate canvases t = every, 2 every, ..., T (and T itself), without materialising them.

    Each pixel's canvas only changes when a stroke whose culled tiles reach it is laid, so the
    canvas sequence of a pixel is piecewise constant: the strokes touching it are sorted, the
    recurrence ``C = C (1 - a) + a rgb`` runs over them (vectorised over pixels, one step per
    overlap depth), and each value is weighted by how many of the chosen canvases show it.
    Equal, up to floating-point, to the mean over ``rasterize_dense(..., return_all=True)``
    frames (tested). ``every=T`` is the "coarse" guidance (last canvas only).

    Args:
        target: (1, 3, H, W) image in [0, 1].
        every: guidance on every k-th intermediate canvas (the last one always counts).
        backend: ``"numba"``: the fused CPU kernel of ``vectorize._paint_kernel`` (the same values
            and gradients; whole paintings ~5x faster on a 2-core CPU, measured by
            ``benchmarks/bench_paint.py --backends``; first-order gradients of the strokes
            only: a double backward raises); ``"torch"``: tensor operations (any device,
            higher-order gradients, gradients of target and background); ``"auto"``: numba for
            CPU tensors when it is installed and target/background need no gradient (pass
            ``"torch"`` for higher-order gradients).

    Returns:
        (canvas (1, 3, H, W), guidance scalar: mean absolute error per pixel and channel,
        averaged over the chosen canvases).
    """
    height, width = int(target.shape[-2]), int(target.shape[-1])
    _check(control, radius, opacity, color, height, width, softness, "paint")
    if int(every) < 1:
        raise ValueError(f"every must be >= 1, got {every!r}")
    dev, dt = control.device, control.dtype
    n = control.shape[0]
    tgt = target.reshape(3, -1).to(dt)
    bg = _background(background, height, width, control).reshape(3, -1)
    ck = (torch.arange(int(every), n + 1, int(every), device=dev) if int(every) <= n
          else torch.zeros(0, dtype=torch.long, device=dev))
    if n == 0 or ck.numel() == 0 or int(ck[-1]) != n:
        ck = torch.cat([ck, torch.tensor([n], device=dev)])
    M = ck.numel()
    if backend not in ("auto", "torch", "numba"):
        raise ValueError(f"backend must be 'auto', 'torch' or 'numba', got {backend!r}")
    # the kernel differentiates the strokes only (not target or background), once
    needs_other = target.requires_grad or (torch.is_tensor(background) and background.requires_grad)
    if backend == "numba" and needs_other:
        raise ValueError("backend 'numba' gives no gradient for target or background; use 'torch'")
    if backend == "numba" or (backend == "auto" and dev.type == "cpu" and not needs_other
                              and _numba_available()):
        from ._paint_kernel import fused_paint_guidance
        canvas, loss = fused_paint_guidance(control, radius, opacity, color, tgt.reshape(3, height, width),
                                            bg.reshape(3, height, width), ck, softness, reach)
        return canvas, loss
    base = (tgt - bg).abs().sum(0)  # per pixel, for canvases that show the background
    gy, gx, s_of, pix, t0 = _near_pairs(control, radius, height, width, tile, softness, reach)
    if s_of.numel() == 0:
        # no strokes, or none shows: a constant loss, still connected to the inputs (zero gradients)
        zero = sum(x.sum() for x in (control, radius, opacity, color)) * 0
        return bg.reshape(1, 3, height, width).clone(), base.sum() / (3 * height * width) + zero
    a = _coverage(control[s_of], radius[s_of], opacity[s_of], pix, softness, t0=t0)
    flat = gy * width + gx
    order = torch.argsort(flat * n + s_of)
    flat, s_of, a = flat[order], s_of[order], a[order]
    first = torch.ones_like(flat, dtype=torch.bool)
    first[1:] = flat[1:] != flat[:-1]
    run = torch.cumsum(first.long(), 0) - 1
    R = int(run[-1]) + 1
    starts = torch.nonzero(first).reshape(-1)
    pos = torch.arange(flat.numel(), device=dev) - starts[run]
    K = int(pos.max()) + 1
    slot = run * K + pos
    A = torch.zeros(R * K, device=dev, dtype=dt).index_put((slot,), a).reshape(R, K)
    RGB = torch.zeros(R * K, 3, device=dev, dtype=dt).index_put((slot,), color[s_of]).reshape(R, K, 3)
    S = torch.full((R * K,), n, device=dev, dtype=torch.long).index_put((slot,), s_of).reshape(R, K)
    rpix = flat[starts]  # the pixel of each run
    T = tgt[:, rpix].t()  # (R, 3)
    V = bg[:, rpix].t()

    def count(lo, hi):  # number of chosen canvases t with lo <= t <= hi
        return (torch.searchsorted(ck, hi, right=True) - torch.searchsorted(ck, lo, right=False)).clamp(min=0)

    # depth first, and unbind (not A[k]): its backward stacks the K gradients once instead of
    # scattering each into a zero (K, R) tensor
    As, RGBs = A.t().unbind(0), RGB.transpose(0, 1).unbind(0)
    S = S.t().contiguous()
    one = torch.ones(R, device=dev, dtype=torch.long)
    loss = (count(one, S[0]) * (T - V).abs().sum(1)).sum()
    last = torch.full_like(S[0], n)
    for k in range(K):
        ak = As[k][:, None]
        V = V * (1 - ak) + ak * RGBs[k]
        nxt = S[k + 1] if k + 1 < K else last
        dur = torch.where(S[k] < n, count(S[k] + 1, nxt), torch.zeros_like(nxt))
        loss = loss + (dur * (T - V).abs().sum(1)).sum()
    untouched = torch.ones(height * width, device=dev, dtype=torch.bool)
    untouched[rpix] = False
    loss = loss + M * base[untouched].sum()
    canvas = bg.clone().index_put((torch.arange(3, device=dev)[:, None], rpix[None]), V.t())
    return canvas.reshape(1, 3, height, width), loss / (M * 3 * height * width)
