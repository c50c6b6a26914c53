"""Gradient refinement of a stroke set against a target ink map through the soft rasterizer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._strokes import StrokeSet

__all__ = ["RefineParams", "refine"]


@dataclass(frozen=True)
class RefineParams:
    """Settings of :func:`refine`.

    Attributes:
        steps: Adam steps.
        lr: learning rate for control points (px per step scale); radii use lr / 4.
        lam_len: weight of the mean stroke length (px), as in fitting.
        lam_curv: weight of the mean integrated squared curvature.
        softness: rasterizer edge softness (px).
        prune_below: after optimising, drop strokes whose mean target ink under their
            coverage is below this (they mostly draw on paper).
        optimize_radius: also optimise the radii.
    """

    steps: int = 60
    lr: float = 0.3
    lam_len: float = 1e-4
    lam_curv: float = 1e-2
    softness: float = 0.5
    prune_below: float = 0.25
    optimize_radius: bool = True

    def __post_init__(self):
        if not isinstance(self.steps, int) or self.steps < 0:
            raise ValueError(f"steps must be an integer >= 0, got {self.steps!r}")
        for k in ("lr", "softness"):
            if not getattr(self, k) > 0:
                raise ValueError(f"{k} must be > 0, got {getattr(self, k)!r}")


def refine(strokes: StrokeSet, target: np.ndarray, params: RefineParams = RefineParams(), *,
           device=None, return_history: bool = False):
    """Optimise control points (and radii) so the rasterized strokes match ``target``.

    Loss: ``mean |raster - target| + lam_len * mean length + lam_curv * mean curvature``,
    minimised with Adam; then strokes that mostly draw on paper are pruned.

    Args:
        strokes: the initial strokes (e.g. from :func:`vectorize.fit_paths`).
        target: float32 (H, W) ink map in [0, 1].
        device: torch device (default CPU); the result is NumPy again.

    Returns:
        refined :class:`StrokeSet` (and the per-step loss list with ``return_history``).
    """
    import torch

    from ._raster import rasterize
    from .bezier import length_curvature_torch

    tgt = np.asarray(target, np.float32)
    if tgt.ndim != 2:
        raise ValueError(f"target must have shape (H, W), got {tgt.shape}")
    if len(strokes) == 0 or params.steps == 0:
        return (strokes, []) if return_history else strokes
    h, w = tgt.shape
    dev = torch.device(device or "cpu")
    T = torch.as_tensor(tgt, device=dev)[None, None]
    ctrl = torch.as_tensor(strokes.control, device=dev).clone().requires_grad_(True)
    rad = torch.as_tensor(strokes.radius, device=dev).clone()
    rad_param = torch.log(torch.expm1(rad.clamp(min=0.3))).requires_grad_(params.optimize_radius)
    op = torch.as_tensor(strokes.opacity, device=dev)
    groups = [{"params": [ctrl], "lr": params.lr}]
    if params.optimize_radius:
        groups.append({"params": [rad_param], "lr": params.lr / 4})
    opt = torch.optim.Adam(groups)
    hist = []
    for _ in range(params.steps):
        opt.zero_grad()
        r = torch.nn.functional.softplus(rad_param)
        img = rasterize(ctrl, r, op, h, w, softness=params.softness)
        ln, cv = length_curvature_torch(ctrl)
        loss = (img - T).abs().mean() + params.lam_len * ln.mean() + params.lam_curv * cv.mean()
        loss.backward()
        opt.step()
        hist.append(float(loss.detach()))
    with torch.no_grad():
        r = torch.nn.functional.softplus(rad_param)
        keep = np.ones(len(strokes), bool)
        if params.prune_below > 0:
            from ._raster import _pixel_grid, coverage

            pix = _pixel_grid(h, w, dev, ctrl.dtype).reshape(-1, 2)
            for s in range(len(strokes)):
                lo = ctrl[s].min(0).values - r[s].max() - 2
                hi = ctrl[s].max(0).values + r[s].max() + 2
                x0, y0 = int(max(0, lo[0].floor())), int(max(0, lo[1].floor()))
                x1, y1 = int(min(w, hi[0].ceil() + 1)), int(min(h, hi[1].ceil() + 1))
                if x1 <= x0 or y1 <= y0:
                    keep[s] = False
                    continue
                sub = pix.reshape(h, w, 2)[y0:y1, x0:x1].reshape(-1, 2)
                c = coverage(ctrl[s][None], r[s][None], op[s][None], sub, params.softness)
                tsub = T[0, 0, y0:y1, x0:x1].reshape(-1)
                mass = float(c.sum())
                keep[s] = mass > 0 and float((c * tsub).sum()) / mass >= params.prune_below
    out = StrokeSet(ctrl.detach().cpu().numpy(), r.cpu().numpy(), strokes.opacity, strokes.color,
                    strokes.group, dict(strokes.meta), strokes.layer).subset(np.flatnonzero(keep))
    return (out, hist) if return_history else out
