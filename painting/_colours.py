"""The best colours for given stroke shapes, in closed form.

A painting's final canvas is linear in the stroke colours: laid in order by
``C = C (1 - a_k) + a_k rgb_k`` over a background ``B``, pixel ``p`` ends as

    C(p) = B(p) prod_k (1 - a_k(p)) + sum_k rgb_k a_k(p) prod_{j > k} (1 - a_j(p)),

so for fixed shapes (points, radii, opacities) the colours that minimise the squared error to
the photo solve one T x T linear system per channel (normal equations; ridge ``lam`` towards
the given colours keeps strokes that do not show, and the system regular). The painter
network predicts the shapes; :func:`solve_colours` gives them their least-squares colours in
one step, with no iteration.
"""

from __future__ import annotations

import numpy as np
import torch

from vectorize import coverage, near_pairs

from ._guidance import _depth_layers
from ._params import params_to_strokes

__all__ = ["solve_colours", "colour_weights"]


@torch.no_grad()
def colour_weights(params: torch.Tensor, width: int, height: int, *, softness: float = 0.5,
                   reach: float = 8.0, tile: int = 8):
    """How much of each stroke's colour each pixel of the final canvas shows.

    Returns (W, w0): W a ``scipy.sparse`` CSR matrix (H * W pixels, T strokes) with
    ``a_k(p) prod_{j > k} (1 - a_j(p))``, and w0 (H * W,) numpy, the background's share
    ``prod_k (1 - a_k(p))``; the canvas is ``W @ rgb + w0[:, None] * background``.
    """
    import scipy.sparse as sp

    p = torch.as_tensor(params).detach().to(torch.float64).cpu()
    T, n_pix = p.shape[0], width * height
    ctrl, rad, op, col = params_to_strokes(p, width, height)
    gy, gx, s_of, pix, t0 = near_pairs(ctrl, rad, height, width, tile, softness, reach)
    w0 = np.ones(n_pix)
    if s_of.numel() == 0:
        return sp.csr_matrix((n_pix, T)), w0
    a = coverage(ctrl[s_of], rad[s_of], op[s_of], pix, softness, t0=t0)
    A, _, S, rpix = _depth_layers(gy * width + gx, s_of, a, col, T)
    # transmittance of the strokes laid after depth k: prod_{j > k} (1 - a_j), depths in stroke order
    through = torch.flip(torch.cumprod(torch.flip(1 - A, [1]), 1), [1])  # prod_{j >= k}
    after = torch.cat([through[:, 1:], torch.ones_like(through[:, :1])], 1)
    keep = S < T  # padded depths (a pixel with fewer strokes) carry no stroke
    rows = rpix[:, None].expand_as(S)[keep].numpy()
    W = sp.csr_matrix(((A * after)[keep].numpy(), (rows, S[keep].numpy())), shape=(n_pix, T))
    w0[rpix.numpy()] = through[:, 0].numpy()
    return W, w0


@torch.no_grad()
def solve_colours(params: torch.Tensor, target: torch.Tensor, *, lam: float = 0.01, background=None,
                  softness: float = 0.5) -> torch.Tensor:
    """``params`` (T, 13) in [0, 1] with each stroke's RGB replaced by the colours that
    minimise the squared error of the final canvas to ``target`` (1, 3, H, W) or (3, H, W) in
    [0, 1] (the canvas of :func:`painting.paint_optimize`), clipped to [0, 1].

    ``lam`` (pixels) pulls each colour towards its given value: a stroke that no pixel shows
    keeps it, and the system stays regular. The shapes are unchanged; the solve is one sparse
    product and one T x T solve per painting (about 0.1 s for 300 strokes at 128 px on a
    CPU). ``background``: white (None) or an RGB triple."""
    if not lam > 0:
        raise ValueError(f"lam must be > 0, got {lam!r}")
    p = torch.as_tensor(params)
    tgt = torch.as_tensor(target)
    if tgt.ndim == 4:
        tgt = tgt[0]
    if p.ndim != 2 or p.shape[1] != 13 or tgt.ndim != 3 or tgt.shape[0] != 3:
        raise ValueError(f"params must be (T, 13) and target (3, H, W); got {tuple(p.shape)} and {tuple(tgt.shape)}")
    height, width = int(tgt.shape[1]), int(tgt.shape[2])
    W, w0 = colour_weights(p, width, height, softness=softness)
    bg = np.ones(3) if background is None else np.asarray(background, np.float64).reshape(3)
    rhs = tgt.detach().cpu().double().numpy().reshape(3, -1).T - w0[:, None] * bg[None]
    given = p[:, 10:13].detach().cpu().double().numpy()
    G = (W.T @ W).toarray() + lam * np.eye(p.shape[0])
    rgb = np.linalg.solve(G, W.T @ rhs + lam * given).clip(0.0, 1.0)
    out = p.clone()
    out[:, 10:13] = torch.from_numpy(rgb).to(p)
    return out
