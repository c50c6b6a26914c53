"""The best colours for given stroke shapes, in closed form.

A painting's final canvas is linear in the stroke colours: laid in order by
``C = C (1 - a_k) + a_k rgb_k`` over a background ``B``, pixel ``p`` ends as

    C(p) = B(p) prod_k (1 - a_k(p)) + sum_k rgb_k a_k(p) prod_{j > k} (1 - a_j(p)),

so for fixed shapes (points, radii, opacities) the colours that minimise the squared error to
the photo solve a T x T linear system per channel (normal equations; ridge ``lam`` towards
the given colours keeps strokes that do not show, and the system regular), kept in [0, 1] by
projected coordinate descent on that small system (a bounded least-squares problem, convex,
solved exactly: no rendering, no learning rate). The painter network predicts the shapes;
:func:`solve_colours` gives them their least-squares colours.
"""

from __future__ import annotations

import functools

import numpy as np
import torch

from vectorize import coverage, near_pairs

from ._guidance import _depth_layers, _numba_available
from ._params import params_to_strokes

__all__ = ["solve_colours", "colour_weights"]


@torch.no_grad()
def colour_weights(params: torch.Tensor, width: int, height: int, *, softness: float = 0.5,
                   reach: float = 8.0, tile: int = 8, dtype=torch.float64):
    """How much of each stroke's colour each pixel of the final canvas shows.

    Returns (W, w0): W a ``scipy.sparse`` CSR matrix (H * W pixels, T strokes) with
    ``a_k(p) prod_{j > k} (1 - a_j(p))``, and w0 (H * W,) numpy, the background's share
    ``prod_k (1 - a_k(p))``; the canvas is ``W @ rgb + w0[:, None] * background``.
    ``dtype``: of the coverage computation (float32 is about twice as fast).
    """
    import scipy.sparse as sp

    p = torch.as_tensor(params).detach().to(dtype).cpu()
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


def _box_cd(G, B, c, sweeps, tol):
    """Minimise 0.5 c^T G c - B^T c per column of c over the box [0, 1] (G positive definite)
    by projected coordinate descent from ``c`` (converges to the box-constrained optimum;
    clipping the unconstrained solution does not: strokes that overlap almost alike get large
    opposite colours, and clipping them paints nonsense)."""
    n = G.shape[0]
    for _ in range(sweeps):
        change = 0.0
        for i in range(n):
            for ch in range(c.shape[1]):
                g = B[i, ch]
                for j in range(n):
                    g -= G[i, j] * c[j, ch]
                new = min(1.0, max(0.0, c[i, ch] + g / G[i, i]))
                change = max(change, abs(new - c[i, ch]))
                c[i, ch] = new
        if change < tol:
            break
    return c


@functools.cache
def _box_descent():
    """:func:`_box_cd`, compiled by numba when it is installed."""
    if _numba_available():
        import numba

        return numba.njit(cache=True)(_box_cd)
    return _box_cd


@torch.no_grad()
def solve_colours(params: torch.Tensor, target: torch.Tensor, *, lam: float = 0.01, background=None,
                  softness: float = 0.5, backend: str = "auto") -> torch.Tensor:
    """``params`` (T, 13) in [0, 1] with each stroke's RGB replaced by the colours in [0, 1]
    that minimise the squared error of the final canvas to ``target`` (1, 3, H, W) or
    (3, H, W) in [0, 1] (the canvas of :func:`painting.paint_optimize`): the normal
    equations, solved, and their solution moved into the box by projected coordinate descent
    (exact for this convex problem; plain clipping is not).

    ``lam`` (pixels) pulls each colour towards its given value: a stroke that no pixel shows
    keeps it, and the system stays regular. The shapes are unchanged. ``background``: white
    (None) or an RGB triple. ``backend``: ``"numba"`` builds the normal equations in one pass
    over the pixels (``painting._kernel``, the coverages of the paint kernel; about 0.07 s in
    all for 300 strokes at 128 px on one loaded CPU thread, measured 2026-12-17),
    ``"torch"`` from :func:`colour_weights` (sparse; about 0.6 s there); ``"auto"``: numba
    when installed."""
    if not lam > 0:
        raise ValueError(f"lam must be > 0, got {lam!r}")
    p = torch.as_tensor(params)
    tgt = torch.as_tensor(target)
    if tgt.ndim == 4:
        tgt = tgt[0]
    if p.ndim != 2 or p.shape[1] != 13 or tgt.ndim != 3 or tgt.shape[0] != 3:
        raise ValueError(f"params must be (T, 13) and target (3, H, W); got {tuple(p.shape)} and {tuple(tgt.shape)}")
    if backend not in ("auto", "torch", "numba"):
        raise ValueError(f"backend must be 'auto', 'torch' or 'numba', got {backend!r}")
    height, width = int(tgt.shape[1]), int(tgt.shape[2])
    bg = np.ones(3) if background is None else np.asarray(background, np.float64).reshape(3)
    given = p[:, 10:13].detach().cpu().double().numpy()
    if backend == "numba" or (backend == "auto" and _numba_available()):
        from ._kernel import normal_equations

        ctrl, rad, op, _ = params_to_strokes(p.detach().double().cpu(), width, height)
        bgim = torch.from_numpy(np.broadcast_to(bg[:, None, None], (3, height, width)).copy())
        G, rhs = normal_equations(ctrl, rad, op, tgt, bgim, softness, 8.0)
    else:
        W, w0 = colour_weights(p, width, height, softness=softness)
        G = (W.T @ W).toarray()
        rhs = W.T @ (tgt.detach().cpu().double().numpy().reshape(3, -1).T - w0[:, None] * bg[None])
    G = G + lam * np.eye(p.shape[0])
    rhs = rhs + lam * given
    # torch's solver: it keeps to torch's thread count (NumPy's BLAS may spin up threads of its own)
    rgb = torch.linalg.solve(torch.from_numpy(G), torch.from_numpy(rhs)).numpy().clip(0.0, 1.0)
    rgb = _box_descent()(np.ascontiguousarray(G), np.ascontiguousarray(rhs), np.ascontiguousarray(rgb), 200, 1e-7)
    out = p.clone()
    out[:, 10:13] = torch.from_numpy(rgb).to(p)
    return out
