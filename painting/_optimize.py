"""Direct optimisation of a painting's strokes (Adam on their logits), with stroke relocation."""

from __future__ import annotations

import math
import time

import numpy as np
import torch

from vectorize import StrokeSet, rasterize

from ._brushes import BRUSHES, PaintParams, guidance_every
from ._guidance import paint_guidance
from ._params import grid_init, logit, params_to_strokes, seed_strokes, shape_penalty

__all__ = ["paint_optimize", "relocate"]


@torch.no_grad()
def relocate(z, opt, tgt, w, h, params: PaintParams, gen, backend) -> int:
    """Re-seed the strokes that barely show (see :class:`PaintParams`) in place: their logits
    in ``z`` (T, 13) and their Adam moments in ``opt``; returns how many moved."""
    canvas, vis = _visible_weight(z, tgt, w, h, backend)
    dead = torch.nonzero(vis < params.relocate_min * w * h).reshape(-1).cpu()
    k = int(dead.numel())
    if k == 0:
        return 0
    new = _seeds_at_error(canvas, tgt, k, w, h, params.init_std, z.shape[0], gen)
    _move_to_top(z, opt, dead, logit(new).to(z))
    return k


def _visible_weight(z, tgt, w, h, backend):
    """The final canvas and each stroke's visible weight on it, summed over pixels:
    d sum(canvas red) / d red_s."""
    T = z.shape[0]
    ctrl, rad, op, col = params_to_strokes(torch.sigmoid(z), w, h)
    with torch.enable_grad():
        colv = col.detach().clone().requires_grad_(True)
        canvas, _ = paint_guidance(ctrl, rad, op, colv, tgt, every=T, backend=backend)
        vis = torch.autograd.grad(canvas[:, 0].sum(), colv)[0][:, 0]
    return canvas, vis


def _seeds_at_error(canvas, tgt, k, w, h, init_std, T, gen):
    """``k`` small new strokes (k, 13) at pixels drawn in proportion to the blurred error,
    with the photo's colour there."""
    err = (canvas - tgt).abs().sum(1, keepdim=True)
    err = torch.nn.functional.avg_pool2d(err, 5, 1, 2, count_include_pad=False).reshape(-1).cpu().double()
    idx = torch.multinomial(err + 1e-12, k, replacement=k > err.numel(), generator=gen)
    iy, ix = idx // w, idx % w
    cen = torch.stack([(ix + 0.5) / w, (iy + 0.5) / h], 1).float()
    rgb = tgt[0, :, iy.to(tgt.device), ix.to(tgt.device)].t().cpu()
    return seed_strokes(cen, rgb, 0.3 * init_std, 0.5 / int(np.ceil(np.sqrt(T))), 0.9, gen)


def _move_to_top(z, opt, dead, new_logits):
    """Replace the ``dead`` strokes' logits by ``new_logits``, zero their Adam moments and move
    them to the end of the stroke order."""
    T = z.shape[0]
    alive = torch.ones(T, dtype=torch.bool)
    alive[dead] = False
    perm = torch.cat([torch.nonzero(alive).reshape(-1), dead]).to(z.device)
    z[dead.to(z.device)] = new_logits
    z.copy_(z[perm])
    st = opt.state.get(z, {})
    for key in ("exp_avg", "exp_avg_sq"):
        if key in st:
            st[key][dead.to(z.device)] = 0
            st[key].copy_(st[key][perm])


def _target(image, size, device):
    """The photo resized so that its longer side is ``size`` (aspect kept, at least 8 px):
    (1, 3, h, w) on ``device``, and (w, h)."""
    import cv2

    img = np.asarray(image, np.float32)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"image must be (H, W, 3), got {img.shape}")
    h0, w0 = img.shape[:2]
    s = size / max(h0, w0)
    w, h = max(8, round(w0 * s)), max(8, round(h0 * s))
    small = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
    tgt = torch.from_numpy(np.ascontiguousarray(small.transpose(2, 0, 1)))[None].to(device)
    return tgt, w, h


def _step_loss(p, tgt, w, h, params: PaintParams, every, perceptual, backend):
    """The loss of one step on parameters ``p`` (T, 13) and the final canvas."""
    brush = BRUSHES[params.brush]
    ctrl, rad, op, col = params_to_strokes(p, w, h)
    canvas, guide = paint_guidance(ctrl, rad, op, col, tgt, every=every, backend=backend)
    loss = params.lam_guide * guide
    if perceptual is not None and params.lam_perc > 0:
        loss = loss + params.lam_perc * perceptual(canvas, tgt)
    if brush.shapes and params.lam_shape > 0:
        loss = loss + params.lam_shape * shape_penalty(p, brush.shapes, params.length_limit,
                                                       params.radius_limit) / p.shape[0]
    return loss, canvas


#: the steps timed for :func:`paint_optimize`'s ``estimate``
ESTIMATE_STEPS = 3


def _remaining(elapsed, done, n_steps, n_coarse, fine_ratio):
    """The whole optimisation's seconds from ``done`` steps in ``elapsed`` s: the coarse steps
    at their pace, the fine ones at that pace times ``fine_ratio`` (their canvas's pixels over
    the coarse canvas's) when the steps timed were coarse ones."""
    pace = elapsed / done
    if done <= n_coarse:
        return pace * n_coarse + pace * fine_ratio * (n_steps - n_coarse)
    return pace * n_steps


def paint_optimize(image: np.ndarray, params: PaintParams = PaintParams(), *, perceptual=None,
                   init: torch.Tensor | None = None, progress: bool = False, device=None,
                   callback=None, backend: str = "auto", colours: str = "given",
                   estimate=None) -> tuple[StrokeSet, dict]:
    """Paint ``image`` (float32 RGB (H, W, 3) in [0, 1]) with ``params.strokes`` strokes.

    The photo is resized so that its longer side is ``params.size`` (aspect kept); the strokes
    are optimised there with Adam on the logits of their 13 parameters. ``init`` (T, 13) in
    [0, 1] replaces the grid initialisation (e.g. a painter network's output: then this is the
    fine-tune). ``colours="solve"`` first replaces the initial strokes' colours by their
    least-squares colours on the canvas (:func:`painting.solve_colours`; ``"given"`` keeps
    them). ``perceptual(pred, target)`` on (1, 3, h, w) tensors adds ``lam_perc`` times it.
    ``backend`` is that of :func:`painting.paint_guidance` (the fused numba kernel on CPU
    where numba is installed, else torch). ``estimate(seconds)``, when given, is called once,
    after the first :data:`ESTIMATE_STEPS` steps, with the time the whole optimisation will
    take at their pace (the coarse steps' pace times the pixel ratio for the fine steps).

    Returns:
        (strokes in pixels of the optimisation canvas with ``meta`` width/height/brush, info
        with the loss history and the final L1 of the last canvas).
    """
    from tqdm import tqdm

    dev = torch.device(device or "cpu")
    tgt, w, h = _target(image, params.size, dev)
    n_steps = int(params.steps)
    n_coarse = int(round(float(params.coarse_fraction) * n_steps))
    if n_coarse:  # coarse to fine: the first n_coarse steps on the photo at half the size
        tgt_c, w_c, h_c = _target(image, max(8, int(params.size) // 2), dev)
    gen = torch.Generator().manual_seed(int(params.seed))
    T = int(params.strokes)
    p0 = grid_init(tgt.cpu(), T, std=params.init_std, generator=gen) if init is None else torch.as_tensor(init)
    if p0.shape != (T, 13):
        raise ValueError(f"init must have shape ({T}, 13), got {tuple(p0.shape)}")
    if colours not in ("given", "solve"):
        raise ValueError(f"colours must be 'given' or 'solve', got {colours!r}")
    if colours == "solve":
        from ._colours import solve_colours

        p0 = solve_colours(p0.to(torch.float32), tgt.cpu())
    z = logit(p0.to(dev, torch.float32)).clone().requires_grad_(True)
    noise = BRUSHES[params.brush].noise
    every = guidance_every(params.brush, T)
    opt = torch.optim.Adam([z], lr=params.lr)
    hist = []
    moved = 0
    R = int(params.relocate_every)
    t_start = time.perf_counter()
    for step in tqdm(range(n_steps), desc="paint", disable=not progress):
        if estimate is not None and step == min(ESTIMATE_STEPS, n_steps - 1) and step:
            estimate(_remaining(time.perf_counter() - t_start, step, n_steps, n_coarse,
                                (w * h) / (w_c * h_c) if n_coarse else 1.0))
        t_s, w_s, h_s = (tgt_c, w_c, h_c) if step < n_coarse else (tgt, w, h)
        if params.lr_schedule == "cosine":
            for g in opt.param_groups:
                g["lr"] = params.lr * (0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * step / max(1, n_steps))))
        if R and step and step % R == 0 and step < 0.8 * n_steps:
            moved += relocate(z, opt, t_s, w_s, h_s, params, gen, backend)
        p = torch.sigmoid(z)
        if noise > 0:
            p = torch.cat([(p[:, :6] + noise * torch.randn(T, 6, generator=gen).to(dev)), p[:, 6:]], 1)
        loss, canvas = _step_loss(p, t_s, w_s, h_s, params, every, perceptual, backend)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        hist.append(float(loss.detach()))
        if callback is not None:
            callback(step, canvas.detach())
    with torch.no_grad():
        p = torch.sigmoid(z)
        ctrl, rad, op, col = params_to_strokes(p, w, h)
        final = rasterize(ctrl, rad, op, h, w, color=col, mode="paint")
        l1 = float((final - tgt).abs().mean())
    strokes = StrokeSet.from_torch(ctrl, rad, op.clamp(0, 1), col.clamp(0, 1))
    strokes.meta.update(width=w, height=h, kind="painting", style=params.brush, brush=params.brush)
    return strokes, {"loss": hist, "l1": l1, "width": w, "height": h, "relocated": moved,
                     "params": p.detach().cpu().numpy()}
