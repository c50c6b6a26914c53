"""The guidance loss of a painting: the final canvas C_T and ``mean_t L1(target, C_t)`` over
chosen intermediate canvases, without materialising them; and the painter network's
training loss built on it."""

from __future__ import annotations

import functools

import torch

from vectorize import background_canvas, check_strokes, coverage, near_pairs

from ._params import params_to_strokes

__all__ = ["paint_guidance", "painter_loss"]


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
        control, radius, opacity, color: the strokes, as :func:`vectorize.rasterize`.
        target: (1, 3, H, W) image in [0, 1].
        every: guidance on every k-th intermediate canvas (the last one always counts).
        backend: ``"numba"``: the fused CPU kernel of ``painting._kernel`` (the same values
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
    check_strokes(control, radius, opacity, color, height, width, softness, "paint")
    if int(every) < 1:
        raise ValueError(f"every must be >= 1, got {every!r}")
    n = control.shape[0]
    tgt = target.reshape(3, -1).to(control.dtype)
    bg = background_canvas(background, height, width, control).reshape(3, -1)
    ck = _chosen_canvases(int(every), n, control.device)
    if _use_numba(backend, control, target, background):
        from ._kernel import fused_paint_guidance

        return fused_paint_guidance(control, radius, opacity, color, tgt.reshape(3, height, width),
                                    bg.reshape(3, height, width), ck, softness, reach)
    return _torch_guidance(control, radius, opacity, color, tgt, bg, ck, height, width, softness, tile, reach)


def _chosen_canvases(every: int, n: int, dev) -> torch.Tensor:
    """The canvas indices t = every, 2 every, ... that the loss looks at, and always t = n."""
    ck = (torch.arange(every, n + 1, every, device=dev) if every <= n
          else torch.zeros(0, dtype=torch.long, device=dev))
    if n == 0 or ck.numel() == 0 or int(ck[-1]) != n:
        ck = torch.cat([ck, torch.tensor([n], device=dev)])
    return ck


def _use_numba(backend, control, target, background) -> bool:
    """Whether the fused kernel computes this call (it differentiates the strokes only, once)."""
    if backend not in ("auto", "torch", "numba"):
        raise ValueError(f"backend must be 'auto', 'torch' or 'numba', got {backend!r}")
    needs_other = target.requires_grad or (torch.is_tensor(background) and background.requires_grad)
    if backend == "numba" and needs_other:
        raise ValueError("backend 'numba' gives no gradient for target or background; use 'torch'")
    return backend == "numba" or (backend == "auto" and control.device.type == "cpu" and not needs_other
                                  and _numba_available())


def _torch_guidance(control, radius, opacity, color, tgt, bg, ck, height, width, softness, tile, reach):
    """:func:`paint_guidance` in tensor operations; ``tgt``/``bg`` are (3, H * W)."""
    n = control.shape[0]
    base = (tgt - bg).abs().sum(0)  # per pixel, for canvases that show the background
    gy, gx, s_of, pix, t0 = near_pairs(control, radius, height, width, tile, softness, reach)
    if s_of.numel() == 0:
        # no strokes, or none shows: a constant loss, still connected to the inputs (zero gradients)
        zero = sum(x.sum() for x in (control, radius, opacity, color)) * 0
        return bg.reshape(1, 3, height, width).clone(), base.sum() / (3 * height * width) + zero
    a = coverage(control[s_of], radius[s_of], opacity[s_of], pix, softness, t0=t0)
    A, RGB, S, rpix = _depth_layers(gy * width + gx, s_of, a, color, n)
    loss, V = _composite_loss(A, RGB, S, tgt[:, rpix].t(), bg[:, rpix].t(), ck, n)
    untouched = torch.ones(height * width, device=control.device, dtype=torch.bool)
    untouched[rpix] = False
    M = ck.numel()
    loss = loss + M * base[untouched].sum()
    canvas = bg.clone().index_put((torch.arange(3, device=control.device)[:, None], rpix[None]), V.t())
    return canvas.reshape(1, 3, height, width), loss / (M * 3 * height * width)


def _depth_layers(flat, s_of, a, color, n):
    """The (stroke, pixel) pairs sorted by pixel, then stroke, packed into R touched pixels x
    K overlap depths: coverage A (R, K), colour RGB (R, K, 3), stroke index S (R, K; ``n``
    where a pixel has fewer strokes) and the pixel of each row (R,)."""
    dev, dt = a.device, a.dtype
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
    return A, RGB, S, flat[starts]


def _composite_loss(A, RGB, S, T, V, ck, n):
    """Run ``V = V (1 - a) + a rgb`` over the depths of every touched pixel (from its
    background ``V`` (R, 3)), summing ``|T - V|`` weighted by how many chosen canvases ``ck``
    show each value. Returns (summed loss, final V (R, 3))."""
    def count(lo, hi):  # number of chosen canvases t with lo <= t <= hi
        return (torch.searchsorted(ck, hi, right=True) - torch.searchsorted(ck, lo, right=False)).clamp(min=0)

    K = A.shape[1]
    # depth first, and unbind (not A[k]): its backward stacks the K gradients once instead of
    # scattering each into a zero (K, R) tensor
    As, RGBs = A.t().unbind(0), RGB.transpose(0, 1).unbind(0)
    S = S.t().contiguous()
    one = torch.ones(A.shape[0], device=A.device, dtype=torch.long)
    loss = (count(one, S[0]) * (T - V).abs().sum(1)).sum()
    last = torch.full_like(S[0], n)
    for k in range(K):
        ak = As[k][:, None]
        V = V * (1 - ak) + ak * RGBs[k]
        nxt = S[k + 1] if k + 1 < K else last
        dur = torch.where(S[k] < n, count(S[k] + 1, nxt), torch.zeros_like(nxt))
        loss = loss + (dur * (T - V).abs().sum(1)).sum()
    return loss, V


def painter_loss(params: torch.Tensor, photos: torch.Tensor, *, every: int, backend: str = "auto"):
    """Training loss of the painter network: the guidance L1 (:func:`paint_guidance`, every
    ``every``-th canvas) of each photo's strokes, averaged over the batch.

    Args:
        params: (B, T, 13) stroke parameters in [0, 1] (:func:`painting.params_to_strokes`).
        photos: (B, 3, S, S) in [0, 1]; the strokes are laid on an S x S canvas.

    Returns:
        scalar tensor, differentiable with respect to ``params``.
    """
    size_h, size_w = int(photos.shape[-2]), int(photos.shape[-1])
    total = 0.0
    for p, x in zip(params, photos):
        ctrl, rad, op, col = params_to_strokes(p, size_w, size_h)
        total = total + paint_guidance(ctrl, rad, op, col, x[None], every=every, backend=backend)[1]
    return total / len(params)
