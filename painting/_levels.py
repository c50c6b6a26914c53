"""Coarse-to-fine painting with a feed-forward painter network, after Paint Transformer (Liu et
al., ICCV 2021): the canvas is cut into levels of patches (1, 2 x 2, 4 x 4, ...), the network
paints every patch of a level in one batched call, and each finer level keeps only the strokes
where the canvas painted so far is still far from the photo.

A level's strokes come out of the network in each patch's own coordinates (points as fractions
of the patch, radii as fractions of its side) and are mapped onto the canvas: points scale with
the patch, radii with its size, so the strokes shrink by half from one level to the next.

Selection (per stroke, not per patch): the residual ``e = mean_c |canvas - photo|`` of the
canvas painted so far, averaged over a box the size of one of the level's stroke cells
(a patch side / ``cells``: the shipped grid decoder puts stroke ``i`` of a patch in cell
``i % cells**2`` of a 10 x 10 grid and keeps its points within 1.5 cells of that cell's
centre), is read at each stroke's centroid; strokes whose value is at most ``threshold`` are
dropped, the others ranked by it. A flat photo thus gets strokes at level 0 only, a photo with
one detailed corner its fine strokes in that corner.

Budget: level 0 may use the whole budget (the network's T strokes or fewer: a level 0 cut
short leaves white holes that finer strokes cannot fill, measured: 0.067 against 0.043 L1 at
128 px with 300 strokes split 150 / 150); a finer level ``l`` may use
``floor(R * w_l / sum_{j >= l} w_j)`` of the ``R`` strokes not yet used, with weights
``w_l = growth**l`` (the last level all of ``R``), never more than the network gave above the
threshold; what a level leaves rolls on to the next. The total is at most ``strokes``, always.
The strokes are laid level by level (``info["levels"]`` counts them), within a level in the
network's stroke order, patch after patch for each stroke index (the grid decoder's layers).

Colours: each level's strokes get their least-squares colours over the canvas of the coarser
levels (:func:`painting.solve_colours` on a shifted photo: with ``w0`` the new strokes'
transmittance and ``B`` the canvas below, the canvas is ``B w0 + S(rgb)``, so solving against
``photo + (1 - B) w0`` over white is the exact problem over ``B``), on the photo resized so its
longer side is ``solve_size``. Rendering uses the fused kernel of
:func:`painting.paint_guidance` (equal to :func:`vectorize.rasterize` up to float rounding).
"""

from __future__ import annotations

import math
import time

import numpy as np
import torch

from vectorize import StrokeSet

from ._api import Painting
from ._guidance import paint_guidance
from ._params import params_to_strokes

__all__ = ["paint_levels", "PATCH", "FINETUNE_SIZE"]

#: the side of the square patches given to ``predict`` (the painter network's input size)
PATCH = 128
#: the most levels (32 x 32 patches at the finest)
MAX_LEVELS = 6
#: the longest side the fine-tune optimises at (the strokes carry over: they are canvas fractions)
FINETUNE_SIZE = 256


def _canvas_target(image, size):
    """The photo resized so that its longer side is ``size`` (aspect kept, each side at least
    8 px, as :func:`painting.paint_optimize` does): (1, 3, h, w) float64, w, h."""
    import cv2

    h0, w0 = image.shape[:2]
    s = size / max(h0, w0)
    w, h = max(8, round(w0 * s)), max(8, round(h0 * s))
    small = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
    return torch.from_numpy(np.ascontiguousarray(small.transpose(2, 0, 1)))[None].double(), w, h


def _default_levels(w, h):
    """Levels until a patch is about :data:`PATCH` px of the canvas (at least one level)."""
    return max(1, 1 + int(round(math.log2(max(w, h) / PATCH)))) if max(w, h) > PATCH else 1


def _patches(image, n):
    """The n x n patches of ``image`` (H, W, 3) as (n*n, 3, PATCH, PATCH) float32 (row-major)
    and their boxes (n*n, 4): x0, y0, x1, y1 as fractions of the canvas."""
    import cv2

    h0, w0 = image.shape[:2]
    out, boxes = [], []
    for j in range(n):
        for i in range(n):
            x0, x1 = i / n, (i + 1) / n
            y0, y1 = j / n, (j + 1) / n
            ax, bx = int(math.floor(x0 * w0)), max(int(math.floor(x0 * w0)) + 1, int(math.ceil(x1 * w0)))
            ay, by = int(math.floor(y0 * h0)), max(int(math.floor(y0 * h0)) + 1, int(math.ceil(y1 * h0)))
            crop = image[ay:by, ax:bx]
            interp = cv2.INTER_AREA if min(crop.shape[:2]) >= PATCH else cv2.INTER_LINEAR
            out.append(cv2.resize(crop, (PATCH, PATCH), interpolation=interp).transpose(2, 0, 1))
            # the box the crop really covers (pixel-aligned), so strokes land where the crop was
            boxes.append((ax / w0, ay / h0, bx / w0, by / h0))
    return torch.from_numpy(np.ascontiguousarray(np.stack(out), dtype=np.float32)), np.asarray(boxes)


def _predict(predict, x, level):
    """``predict(x)`` checked: (N, T, 13) float64 in [0, 1]."""
    with torch.no_grad():
        y = predict(x)
    y = torch.as_tensor(y).detach().cpu().double()
    if y.ndim != 3 or y.shape[0] != x.shape[0] or y.shape[2] != 13:
        raise ValueError(f"predict must return (N, T, 13) for N = {x.shape[0]} patches, got {tuple(y.shape)} "
                         f"at level {level}")
    if not torch.isfinite(y).all():
        raise ValueError(f"predict returned non-finite parameters at level {level}")
    return y.clamp(0.0, 1.0)


def _to_canvas(p, boxes, w, h):
    """(N, T, 13) patch parameters -> (N, T, 13) canvas parameters: points scaled into each
    patch's box, radii by the patch's mean side over the canvas' longer side."""
    b = torch.from_numpy(boxes).to(p)
    x0, y0 = b[:, None, 0:1], b[:, None, 1:2]
    bw, bh = b[:, None, 2:3] - x0, b[:, None, 3:4] - y0
    q = p.clone()
    q[..., 0:6:2] = x0 + p[..., 0:6:2] * bw
    q[..., 1:6:2] = y0 + p[..., 1:6:2] * bh
    q[..., 6:8] = p[..., 6:8] * (bw * w + bh * h) / 2 / max(w, h)
    return q


def _render(p, w, h, background=None):
    """The canvas (1, 3, h, w) of strokes ``p`` (T, 13) over ``background`` (1, 3, h, w; None:
    white), as :func:`painting.render_painting` composites (the fused kernel)."""
    from ._render import _canvas

    ctrl, rad, op, col = params_to_strokes(p, w, h)
    with torch.no_grad():
        return _canvas(ctrl, rad, op, col, h, w, 0.5, None if background is None else background[0])


def _select(cand, err, w, h, cell, threshold, quota):
    """Indices (into the flattened (N*T,) candidates, in drawing order) of at most ``quota``
    strokes whose residual ``err`` (h, w), box-averaged over ``cell`` px, at their centroid is
    above ``threshold``, the largest first."""
    import cv2

    k = max(1, int(round(cell)))
    e = cv2.blur(err, (k, k), borderType=cv2.BORDER_REPLICATE)
    flat = cand.reshape(-1, 13)
    cx = ((flat[:, 0] + flat[:, 2] + flat[:, 4]) / 3 * w).long().clamp(0, w - 1).numpy()
    cy = ((flat[:, 1] + flat[:, 3] + flat[:, 5]) / 3 * h).long().clamp(0, h - 1).numpy()
    score = e[cy, cx]
    idx = np.nonzero(score > threshold)[0]
    if idx.size > quota:  # the largest residuals; ties by index (stable, deterministic)
        idx = idx[np.argsort(-score[idx], kind="stable")[:quota]]
    # drawing order: the network's stroke order, patch by patch within each stroke index
    n, t = cand.shape[:2]
    order = (idx % t) * n + idx // t
    return idx[np.argsort(order, kind="stable")]


def _solve(p, below, tgt_s, ws, hs, lam):
    """``p`` (k, 13) with the least-squares colours over the canvas ``below`` (1, 3, hs, ws),
    against the photo ``tgt_s`` at that size."""
    from ._colours import solve_colours

    black = p.clone()
    black[:, 10:13] = 0.0
    w0 = _render(black, ws, hs)  # the new strokes' transmittance, in every channel
    shifted = tgt_s + (1.0 - below) * w0
    return solve_colours(p, shifted, lam=lam)


def _tune_level(p, below, tgt, steps, lr):
    """``steps`` Adam steps on one level's strokes ``p`` (k, 13) over the fixed canvas ``below``
    of the coarser levels, against ``tgt`` (both (1, 3, h, w), at the level's resolution), the
    final canvas' L1 (the fused kernel: only these strokes are composited)."""
    from ._params import logit

    h, w = tgt.shape[-2:]
    z = logit(p.float()).clone().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=lr)
    bg, t = below[0].float(), tgt.float()
    for _ in range(steps):
        ctrl, rad, op, col = params_to_strokes(torch.sigmoid(z), w, h)
        _, loss = paint_guidance(ctrl, rad, op, col, t, every=z.shape[0], background=bg)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    return torch.sigmoid(z).detach().double()


def _resize(t, w, h):
    """(1, 3, H, W) -> (1, 3, h, w) by area averaging (bilinear when growing)."""
    if t.shape[-1] == w and t.shape[-2] == h:
        return t
    mode = "area" if w <= t.shape[-1] else "bilinear"
    return torch.nn.functional.interpolate(t, size=(h, w), mode=mode)


def _check_args(image, predict, strokes, size, levels, threshold, growth, solve_size, cells, finetune_steps,
                finetune_lr, brush, seed, lam, level_steps=0):
    """Every argument of :func:`paint_levels`, checked before any work (a ValueError names it):
    the photo as float32 (H, W, 3) in [0, 1] and the numbers as their types."""
    from sketchcore.checks import check_image, check_in, check_int, check_range, check_seed

    from ._brushes import BRUSHES

    if not callable(predict):
        raise ValueError(f"predict must be a callable (patches (N, 3, {PATCH}, {PATCH}) -> (N, T, 13)), "
                         f"got {type(predict).__name__}")
    img = check_image(image, channels=(3,))
    out = dict(strokes=check_int(strokes, "strokes", 1, 10_000), size=check_int(size, "size", 16, 4096),
               levels=None if levels is None else check_int(levels, "levels", 1, MAX_LEVELS),
               threshold=check_range(threshold, "threshold", 0.0, 1.0),
               growth=check_range(growth, "growth", 0.0, 16.0, lo_open=True),
               solve_size=check_int(solve_size, "solve_size", 16, 4096), cells=check_int(cells, "cells", 1, 64),
               finetune_steps=check_int(finetune_steps, "finetune_steps", 0, 100_000),
               finetune_lr=check_range(finetune_lr, "finetune_lr", 0.0, 10.0, lo_open=True),
               brush=check_in(brush, "brush", tuple(BRUSHES)), seed=check_seed(seed, "seed", allow_generator=False),
               lam=check_range(lam, "lam", 0.0, 1e6, lo_open=True),
               level_steps=check_int(level_steps, "level_steps", 0, 100_000))
    if out["finetune_steps"] and out["size"] > 1024:
        raise ValueError(f"finetune_steps > 0 needs size <= 1024 (paint_optimize's bound), got size = {size}")
    return img, out


def paint_levels(image: np.ndarray, predict, *, strokes: int = 2000, size: int = 512, levels: int | None = None,
                 threshold: float = 0.02, growth: float = 1.0, solve_size: int = 256, cells: int = 10,
                 finetune_steps: int = 0, finetune_lr: float = 0.05, brush: str = "coarse", seed: int = 0,
                 lam: float = 0.01, estimate=None, perceptual=None, level_steps: int = 0) -> Painting:
    """Paint a photo coarse to fine with a painter network, at most ``strokes`` strokes.

    Args:
        image: float RGB photo (H, W, 3) in [0, 1].
        predict: the network, ``predict(patches) -> (N, T, 13)`` parameters in [0, 1] in each
            patch's own coordinates (:func:`painting.params_to_strokes`' layout); ``patches`` a
            float32 torch tensor (N, 3, 128, 128) in [0, 1] (channels first, RGB; one call
            per level, all its patches). For ``net, _ = gan.cached_painter(path)``: ``net.eval()``
            and ``predict = net``.
        strokes: the budget, an integer in [1, 10000]; never exceeded.
        size: the canvas' longer side in px, in [16, 4096] (the photo's aspect kept).
        levels: how many levels (level ``l`` is ``2**l`` x ``2**l`` patches), in [1, 6];
            None: until a patch is about 128 px of the canvas (1 level at ``size`` <= 128,
            3 at 512, 4 at 1024).
        threshold: the residual (mean absolute RGB error over a stroke cell, in [0, 1]) above
            which a finer stroke is kept; see the module's docstring.
        growth: level ``l``'s weight ``growth**l`` in the budget split, in (0, 16].
        solve_size: the longer side at which the colours are solved (at most ``size``).
        cells: cells per patch side of the selection's error boxes (10: the shipped grid
            decoder), in [1, 64].
        finetune_steps: Adam steps of :func:`painting.paint_optimize` from the strokes
            (``brush``, no relocation, so the levels keep their order), on the photo at
            :data:`FINETUNE_SIZE` (256) px or ``size`` if smaller; 0 (default) for none;
            in [0, 100000], needs ``size`` <= 1024.
        finetune_lr: its Adam learning rate on the stroke logits, in (0, 10].
        brush: the fine-tune's brush (:data:`painting.BRUSHES`), ``"coarse"`` by default.
        seed: the fine-tune's seed (the levels themselves draw nothing at random).
        lam: the colour solve's ridge (:func:`painting.solve_colours`).
        estimate: optional ``estimate(seconds)``, called once with the time the painting will
            take: after level 1 of three or more levels with ``level_steps`` (the finer levels
            at its pace per stroke), else early in the joint fine-tune (:func:`painting.paint_optimize`).
        perceptual: an optional extra loss of the fine-tune, ``perceptual(pred, target)``.
        level_steps: Adam steps on each level's own strokes right after its colours, over the
            fixed canvas of the coarser levels, at the level's resolution (``128 * 2**l`` px,
            at most ``size``); 0 (default): none.

    Returns:
        :class:`painting.Painting`: strokes in px of the ``w`` x ``h`` canvas (``meta`` width,
        height), level by level; ``info``: ``levels`` (strokes per level, a list of ints),
        ``l1`` (mean absolute RGB difference to the photo resized to the canvas, at canvas
        size), ``seconds``, ``width``, ``height``, ``params`` ((T, 13) numpy in [0, 1]).

    Example:
        net, _ = gan.cached_painter(gan.DEFAULT_PAINTER)
        p = paint_levels(photo, net.eval(), strokes=2000, size=512)
        p.render(1024)
    """
    t0 = time.perf_counter()
    img, a = _check_args(image, predict, strokes, size, levels, threshold, growth, solve_size, cells,
                         finetune_steps, finetune_lr, brush, seed, lam, level_steps)
    tgt, w, h = _canvas_target(img, a["size"])
    n_levels = a["levels"] or _default_levels(w, h)
    s = min(a["solve_size"], a["size"]) / max(w, h)
    ws, hs = max(8, round(w * s)), max(8, round(h * s))
    tgt_s = _resize(tgt, ws, hs)
    canvas = torch.ones_like(tgt)
    chosen, counts, remaining = [], [], a["strokes"]
    t_level = t0
    weights = [a["growth"] ** k for k in range(n_levels)]
    for lev in range(n_levels):
        # level 0 may take the whole budget (a partial level 0 leaves holes); the rest split by weight
        quota = remaining if lev in (0, n_levels - 1) else int(remaining * weights[lev] / sum(weights[lev:]))
        if quota <= 0:
            counts.append(0)
            continue
        n = 2 ** lev
        x, boxes = _patches(img, n)
        cand = _to_canvas(_predict(predict, x, lev), boxes, w, h)
        err = (canvas - tgt).abs().mean(1)[0].numpy().astype(np.float32)
        idx = _select(cand, err, w, h, max(w, h) / n / a["cells"], a["threshold"], quota)
        counts.append(int(idx.size))
        if idx.size == 0:
            continue
        p = _solve(cand.reshape(-1, 13)[torch.from_numpy(idx)], _resize(canvas, ws, hs), tgt_s, ws, hs, a["lam"])
        if a["level_steps"]:
            r = min(a["size"], PATCH * 2 ** lev) / max(w, h)
            wl, hl = max(8, round(w * r)), max(8, round(h * r))
            p = _tune_level(p, _resize(canvas, wl, hl), _resize(tgt, wl, hl), a["level_steps"], a["finetune_lr"])
        canvas = _render(p, w, h, canvas)
        chosen.append(p)
        remaining -= int(idx.size)
        if lev == 0:
            t_level = time.perf_counter()
        elif estimate is not None and lev == 1 and n_levels > 2 and a["level_steps"]:
            # the finer levels cost about their stroke counts at level 1's pace (finer strokes on
            # a finer canvas: about the same pixels each; level 0's time has the start-up in it)
            now = time.perf_counter()
            estimate(now - t0 + (now - t_level) * remaining / max(1, int(idx.size)))
    params = torch.cat(chosen) if chosen else torch.zeros(0, 13, dtype=torch.float64)
    if a["finetune_steps"] and params.shape[0]:
        params, canvas = _finetune(img, params, a, w, h, estimate, perceptual)
    return _result(params, canvas, tgt, w, h, counts, a, t0)


def _finetune(img, params, a, w, h, estimate=None, perceptual=None):
    """:func:`painting.paint_optimize` from ``params`` (no relocation, so the levels keep their
    order): the new (T, 13) parameters and their canvas."""
    from ._brushes import PaintParams
    from ._optimize import paint_optimize

    pp = PaintParams(strokes=params.shape[0], size=min(a["size"], FINETUNE_SIZE), steps=a["finetune_steps"],
                     brush=a["brush"], seed=a["seed"], relocate_every=0, lr=a["finetune_lr"])
    _, info = paint_optimize(img, pp, init=params.float(), estimate=estimate, perceptual=perceptual)
    p = torch.from_numpy(info["params"]).double()
    return p, _render(p, w, h)


def _result(params, canvas, tgt, w, h, counts, a, t0):
    """The :class:`Painting` of ``params`` on the w x h canvas."""
    ctrl, rad, op, col = params_to_strokes(params, w, h)
    strokes = StrokeSet.from_torch(ctrl, rad, op.clamp(0, 1), col.clamp(0, 1))
    strokes.meta.update(width=w, height=h, kind="painting", style=a["brush"], brush=a["brush"])
    l1 = float((canvas - tgt).abs().mean())
    info = {"levels": counts, "l1": l1, "width": w, "height": h, "params": params.float().numpy(),
            "seconds": time.perf_counter() - t0}
    return Painting(strokes, info)
