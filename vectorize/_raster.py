"""Soft SDF rasterizer of quadratic Bézier strokes (torch; CPU or CUDA).

Coverage of pixel p by stroke s is ``c = o_s(t*) sigmoid((r_s(t*) - d(p, B_s)) / softness)``
with ``d`` the exact distance from p to the curve and ``t*`` the closest curve parameter.
``t*`` is found without gradient from the closed-form roots of the cubic
``(B(t) - p) . B'(t) = 0`` (checked against t = 0 and 1); the distance is then computed
with autograd at fixed ``t*``, which by the envelope theorem is the exact gradient.
"""

from __future__ import annotations

import torch
from torch import nn

from .bezier import closest_t_torch as closest_t
from .bezier import evaluate as bezier_points
from .bezier import power_coefficients

__all__ = ["closest_t", "bezier_points", "rasterize", "rasterize_dense", "Rasterizer", "coverage", "near_pairs",
           "background_canvas", "check_strokes"]


def coverage(control, radius, opacity, pix, softness, t0=None):
    """Coverage (...,) of pixel centres ``pix`` (..., 2) by strokes broadcast against them:
    ``o(t*) sigmoid((r(t*) - d) / softness)``, differentiable.

    ``t*`` is found without gradient (or given as ``t0``); one Newton step on
    ``F(t) = (B(t) - p) . B'(t)`` taken *with* gradient leaves its value at the root but gives
    ``dt*/dtheta = -F_theta / F_t`` (implicit function theorem), which the radius and opacity
    at ``t*`` need. The distance itself needs no such term (envelope theorem).
    """
    if t0 is None:
        t0 = closest_t(control, pix)
    _, A, Bv = power_coefficients(control)
    q = bezier_points(control, t0) - pix
    d1 = 2 * (A + t0[..., None] * Bv)  # B'(t0) from the same A, Bv: one autograd graph
    F = (q * d1).sum(-1)
    Ft = (d1 * d1).sum(-1) + 2 * (q * Bv).sum(-1)
    interior = (t0 > 1e-6) & (t0 < 1 - 1e-6) & (Ft > 1e-9)
    t = torch.where(interior, t0 - F / torch.where(interior, Ft, torch.ones_like(Ft)), t0)
    diff = bezier_points(control, t) - pix
    dist = torch.sqrt((diff * diff).sum(-1) + 1e-8)
    r = radius[..., 0] * (1 - t) + radius[..., 1] * t
    o = opacity[..., 0] * (1 - t) + opacity[..., 1] * t
    return o * torch.sigmoid((r - dist) / softness)


#: the old private name (benchmarks/bench_raster.py imports it)
_coverage = coverage


def check_strokes(control, radius, opacity, color, height, width, softness, mode):
    """Guard clauses of the rasterizer's arguments (shapes, canvas size, softness, mode)."""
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
    check_strokes(control, radius, opacity, color, height, width, softness, mode)
    n = control.shape[0]
    pix = _pixel_grid(height, width, control.device, control.dtype).reshape(1, -1, 2)
    if n == 0:
        cov = torch.zeros(0, height * width, device=control.device, dtype=control.dtype)
    else:
        cov = coverage(control[:, None], radius[:, None], opacity[:, None], pix, softness)
    if mode == "ink":
        ink = 1 - torch.prod(1 - cov, dim=0)
        return ink.reshape(1, 1, height, width)
    canvas = background_canvas(background, height, width, control)
    frames = []
    for s in range(n):
        a = cov[s].reshape(1, 1, height, width)
        canvas = canvas * (1 - a) + a * color[s].view(1, 3, 1, 1)
        if return_all:
            frames.append(canvas[0])
    if return_all:
        return canvas, (torch.stack(frames) if frames else canvas.new_zeros(0, 3, height, width))
    return canvas


def background_canvas(background, height, width, like):
    """(1, 3, H, W) paint background: white, an RGB colour (3,) or an image (3, H, W); on the
    device and dtype of ``like``."""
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


def near_pairs(control, radius, height, width, tile, softness, reach):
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
    check_strokes(control, radius, opacity, color, height, width, softness, mode)
    dev, dt = control.device, control.dtype
    n = control.shape[0]
    gy, gx, sidx, pix, t0 = near_pairs(control, radius, height, width, tile, softness, reach)
    if sidx.numel() == 0:  # no strokes, or none on the canvas
        if mode == "ink":
            return torch.zeros(1, 1, height, width, device=dev, dtype=dt)
        return background_canvas(background, height, width, control).clone()
    cov = coverage(control[sidx], radius[sidx], opacity[sidx], pix, softness, t0=t0)
    flat = gy * width + gx
    logt = torch.log1p(-cov.clamp(max=1 - 1e-6))
    total = torch.zeros(height * width, device=dev, dtype=dt).index_add(0, flat, logt)
    if mode == "ink":
        return (1 - torch.exp(total)).reshape(1, 1, height, width)
    # paint: C_N = C_0 prod_s (1 - a_s) + sum_s a_s rgb_s prod_{s' > s} (1 - a_s')
    order = torch.argsort(flat * n + sidx)
    fs, ls = flat[order], logt[order]
    # the prefix sums run over every pair of the canvas, so they grow to millions (an opaque
    # pixel adds log(1e-6) = -13.8); in float32 the difference of two of them then loses whole
    # units, and exp() of that error reached 0.19 of a pixel at 512 px, 300 strokes. float64
    # keeps the within-pixel sums exact to ~1e-8 at any size.
    csum = torch.cumsum(ls.double(), 0)
    # inclusive prefix within each pixel's run = csum - csum just before the run starts
    first = torch.ones_like(fs, dtype=torch.bool)
    first[1:] = fs[1:] != fs[:-1]
    run_start = torch.cummax(torch.where(first, torch.arange(fs.numel(), device=dev),
                                         torch.zeros_like(fs)), 0).values
    before = torch.where(run_start > 0, csum[(run_start - 1).clamp(min=0)], torch.zeros_like(csum))
    incl = (csum - before).to(dt)
    suffix_excl = total[fs] - incl  # sum of log(1 - a) over later strokes at this pixel
    w = cov[order] * torch.exp(suffix_excl)
    rgb = color[sidx[order]]
    contrib = torch.zeros(height * width, 3, device=dev, dtype=dt).index_add(0, fs, w[:, None] * rgb)
    bg = background_canvas(background, height, width, control)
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
