"""The 13-parameter stroke layout of a painting, its grid initialisation and shape penalties.

Each stroke is 13 numbers in [0, 1]: start, middle and end points (x, y as fractions of the
canvas width / height), radius at start and end (fractions of the canvas' longer side),
transparency at start and end, and RGB.
"""

from __future__ import annotations

import numpy as np
import torch

__all__ = ["params_to_strokes", "grid_init", "seed_strokes", "shape_penalty", "logit"]


def logit(p):
    """Inverse sigmoid of ``p`` clamped to [1e-4, 1 - 1e-4] (the optimised variables)."""
    p = torch.as_tensor(p).clamp(1e-4, 1 - 1e-4)
    return torch.log(p) - torch.log1p(-p)


def grid_init(target: torch.Tensor, strokes: int, *, std: float = 0.1, generator=None) -> torch.Tensor:
    """The paper's grid initialisation: ceil(sqrt T)^2 grid centres (the first T used), end
    points drawn around each centre with standard deviation ``std`` (canvas fractions), colour
    sampled from the target (1, 3, H, W) at the centre. Returns (T, 13) parameters in [0, 1]."""
    g = int(np.ceil(np.sqrt(strokes)))
    cy, cx = torch.meshgrid((torch.arange(g) + 0.5) / g, (torch.arange(g) + 0.5) / g, indexing="ij")
    c = torch.stack([cx.reshape(-1), cy.reshape(-1)], 1)[:strokes].to(target.dtype)
    h, w = target.shape[-2:]
    iy = (c[:, 1] * h).long().clamp(0, h - 1)
    ix = (c[:, 0] * w).long().clamp(0, w - 1)
    return seed_strokes(c, target[0, :, iy, ix].t(), std, 0.5 / g, 0.8, generator)  # about a cell wide


def seed_strokes(centre, rgb, std, radius, opacity, generator):
    """(k, 13) strokes: end points drawn around each centre (k, 2) (standard deviation
    ``std``), the middle point between them, constant radius and opacity, colour ``rgb``
    (k, 3); clamped to [0, 1]."""
    k, dt = centre.shape[0], centre.dtype
    p0 = centre + std * torch.randn(k, 2, generator=generator, dtype=dt)
    p2 = centre + std * torch.randn(k, 2, generator=generator, dtype=dt)
    return torch.cat([p0, (p0 + p2) / 2, p2, torch.full((k, 2), radius, dtype=dt),
                      torch.full((k, 2), opacity, dtype=dt), rgb.to(dt)], 1).clamp(0, 1)


def params_to_strokes(p: torch.Tensor, width: int, height: int):
    """(T, 13) parameters in [0, 1] -> (control (T,3,2) px, radius (T,2) px, opacity, colour)."""
    scale = torch.tensor([width, height], dtype=p.dtype, device=p.device)
    ctrl = p[:, :6].reshape(-1, 3, 2) * scale
    rad = p[:, 6:8] * max(width, height) + 0.25
    return ctrl, rad, p[:, 8:10], p[:, 10:13]


def shape_penalty(p, kinds, length_limit, radius_limit):
    """``sum_s max(0, S_s - T_s)`` over the (T, 13) strokes ``p`` for the penalties in
    ``kinds``: ``"length"`` (control-polygon length, canvas fractions) against
    ``length_limit``, ``"radius"`` (mean of the two radii) against ``radius_limit``."""
    from vectorize.bezier import control_polygon_length

    pen = p.new_zeros(())
    if "length" in kinds:
        arc = control_polygon_length(p[:, :6].reshape(-1, 3, 2))
        pen = pen + torch.relu(arc - length_limit).sum()
    if "radius" in kinds:
        pen = pen + torch.relu(p[:, 6:8].mean(1) - radius_limit).sum()
    return pen
