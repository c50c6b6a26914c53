"""Geometry of quadratic Bézier curves, in one place: evaluation, derivative, closest point,
length and curvature.

A curve is its control points ``control`` (..., 3, 2) = P0, P1, P2 in pixels, with
``B(t) = (1 - t)^2 P0 + 2 (1 - t) t P1 + t^2 P2``, t in [0, 1]. In the power basis
``B(t) = P0 + 2 t a + t^2 b`` with ``a = P1 - P0`` and ``b = P2 - 2 P1 + P0``, so
``B'(t) = 2 (a + t b)`` and ``B'' = 2 b``.

Functions without a backend in their name take NumPy arrays or torch tensors alike (the same
arithmetic, so the same bits, on either); ``*_np`` take NumPy arrays and ``*_torch`` torch
tensors where the two differ (an iterative NumPy solver against a closed-form, gradient-free
torch one; torch versions are differentiable).

Example:
    >>> import numpy as np
    >>> from vectorize import bezier
    >>> c = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0]])
    >>> bezier.evaluate(c, np.array([0.0, 0.5, 1.0]))
    array([[0., 0.],
           [1., 1.],
           [2., 0.]])
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["evaluate", "derivative", "power_coefficients", "control_polygon_length",
           "closest_t_np", "closest_t_torch", "length_curvature_np", "length_curvature_grad_np",
           "length_curvature_torch", "TRAPEZOID_T", "TRAPEZOID_W"]

#: the parameters (9, from 0 to 1) and trapezoid weights of the NumPy length/curvature integrals
TRAPEZOID_T = np.linspace(0.0, 1.0, 9)
TRAPEZOID_W = np.full(len(TRAPEZOID_T), 1.0 / (len(TRAPEZOID_T) - 1))
TRAPEZOID_W[[0, -1]] *= 0.5
#: coarse parameters that seed the NumPy closest-point search
_GRID = np.linspace(0, 1, 11)


def power_coefficients(control):
    """(P0, a, b) of ``B(t) = P0 + 2 t a + t^2 b`` for control (..., 3, 2): each (..., 2)."""
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    return p0, p1 - p0, p2 - 2 * p1 + p0


def evaluate(control, t):
    """B(t) for control (..., 3, 2) and t (...) (broadcast against ``control[..., 0, 0]``)
    -> (..., 2); NumPy or torch."""
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    t = t[..., None]
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t**2 * p2


def derivative(control, t, *, basis: str = "power"):
    """B'(t) for control (..., 3, 2) and t (...) -> (..., 2); NumPy or torch.

    ``basis="power"``: ``2 (a + t b)`` (what the solvers use); ``"bernstein"``:
    ``2 (1 - t) (P1 - P0) + 2 t (P2 - P1)`` (the painting SVG's outlines). The two agree up to
    rounding; each caller keeps the one its outputs were made with, bit for bit."""
    if basis == "power":
        _, a, b = power_coefficients(control)
        return 2 * (a + t[..., None] * b)
    if basis != "bernstein":
        raise ValueError(f"basis must be 'power' or 'bernstein', got {basis!r}")
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    t = t[..., None]
    return 2 * (1 - t) * (p1 - p0) + 2 * t * (p2 - p1)


def control_polygon_length(control):
    """|P1 - P0| + |P2 - P1| (...,) of control (..., 3, 2), an upper bound of the curve's
    length; NumPy or torch (differentiable)."""
    p0, p1, p2 = control[..., 0, :], control[..., 1, :], control[..., 2, :]
    if isinstance(control, np.ndarray):
        return np.linalg.norm(p0 - p1, axis=-1) + np.linalg.norm(p1 - p2, axis=-1)
    return (p0 - p1).norm(dim=-1) + (p1 - p2).norm(dim=-1)


def closest_t_np(control, points, t=None, *, steps: int = 3, basis: str = "power"):
    """Closest parameter t (N,) of each point (N, 2) on its curve, NumPy: the best of 11
    coarse samples (or the warm start ``t``), then ``steps`` Newton steps on
    ``F(t) = (B(t) - p) . B'(t)``, clipped to [0, 1].

    Args:
        control: (N, 3, 2) one curve per point, or (3, 2) one curve for all points.
        points: (N, 2).
        basis: how B(t) is evaluated: ``"power"`` (``P0 + 2 t a + t^2 b``, the batched fit) or
            ``"bernstein"`` (:func:`evaluate`, the one-segment energy); equal up to rounding.
    """
    if basis not in ("power", "bernstein"):
        raise ValueError(f"basis must be 'power' or 'bernstein', got {basis!r}")
    control = np.asarray(control)
    if control.ndim == 2:
        control = np.broadcast_to(control, (len(points), 3, 2))
    c0, a, bb = power_coefficients(control)

    def at(tt):  # B(tt) for tt (N, K, 1) or (N, 1)
        if basis == "bernstein":
            return evaluate(control[:, None] if tt.ndim == 3 else control, tt[..., 0])
        if tt.ndim == 3:
            return c0[:, None] + 2 * tt * a[:, None] + tt**2 * bb[:, None]
        return c0 + 2 * tt * a + tt**2 * bb

    if t is None:
        t = _GRID[np.argmin(((points[:, None] - at(_GRID[None, :, None])) ** 2).sum(-1), axis=1)]
    for _ in range(steps):
        tt = t[:, None]
        q = at(tt) - points
        d1 = 2 * (a + tt * bb)
        f = (q * d1).sum(1)
        fp = (d1 * d1).sum(1) + 2 * (q * bb).sum(1)
        t = np.clip(t - f / np.where(np.abs(fp) > 1e-12, fp, 1e-12), 0, 1)
    return t


def _cbrt(x):
    import torch

    return torch.sign(x) * torch.abs(x).pow(1.0 / 3.0)


def closest_t_torch(control, points):
    """Exact closest parameter t* in [0, 1] on each curve for each point, torch, without
    gradient: the real roots of the cubic ``(B(t) - p) . B'(t) = 0`` in closed form, checked
    against t = 0 and 1.

    Args:
        control: (..., 3, 2) control points.
        points: (..., 2) query points, broadcastable against ``control[..., 0, :]``.

    Returns:
        (...) t* without gradient.
    """
    import torch

    with torch.no_grad():
        p0, A, Bv = power_coefficients(control)
        m = p0 - points
        a = (Bv * Bv).sum(-1)
        b = 3 * (A * Bv).sum(-1)
        c = 2 * (A * A).sum(-1) + (m * Bv).sum(-1)
        d = (m * A).sum(-1)
        a, b, c, d = torch.broadcast_tensors(a, b, c, d)
        cands = _cubic_roots(a, b, c, d) + [torch.zeros_like(a), torch.ones_like(a)]
        ts = torch.stack([torch.nan_to_num(x, nan=0.0).clamp(0, 1) for x in cands], -1)  # (..., 5)
        pts = evaluate(control[..., None, :, :], ts)
        dist = ((pts - points[..., None, :]) ** 2).sum(-1)
        best = dist.argmin(-1, keepdim=True)
        return ts.gather(-1, best)[..., 0]


def _cubic_roots(a, b, c, d):
    """Three candidate real roots of ``a t^3 + b t^2 + c t + d`` (repeated where there is one;
    the linear root where ``a`` vanishes: a straight, uniformly parametrised curve)."""
    import torch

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
    lin = -d / torch.where(c.abs() > eps, c, torch.ones_like(c))
    deg = a.abs() <= eps
    return [torch.where(deg, lin, x) for x in cands]


def length_curvature_np(control):
    """Length (S,) (px) and integrated squared curvature (S,) (1/px) of curves (S, 3, 2),
    NumPy, by the trapezoid rule on :data:`TRAPEZOID_T`."""
    _, _, bb = power_coefficients(control)
    d1 = derivative(control[:, None], TRAPEZOID_T[None, :])  # (S, T, 2)
    sp = np.linalg.norm(d1, axis=2) + 1e-9
    cross = np.abs(d1[..., 0] * 2 * bb[:, None, 1] - d1[..., 1] * 2 * bb[:, None, 0])
    kappa = cross / sp**3
    return sp @ TRAPEZOID_W, (kappa**2 * sp) @ TRAPEZOID_W


def length_curvature_grad_np(p0, p1, p2):
    """Length and integrated squared curvature of curves with the given P0, P1, P2 (S, 2) each,
    and their analytic gradients with respect to P1, NumPy: ``(length (S,), curvature (S,),
    d length / d P1 (S, 2), d curvature / d P1 (S, 2))``. The speed is floored at 1e-2 px
    (no gradient below) so that degenerate curves stay finite."""
    w = TRAPEZOID_W
    _, A, Bv = power_coefficients(np.stack([p0, p1, p2], 1))
    ts = TRAPEZOID_T[None, :, None]
    d1 = 2 * (A[:, None] + ts * Bv[:, None])  # (S, T, 2)
    raw = np.sqrt((d1 * d1).sum(-1) + 1e-6)
    live = raw > 1e-2
    sp = np.maximum(raw, 1e-2)
    c = 2 * (1 - 2 * TRAPEZOID_T)[None, :, None]  # d d1 / d P1 (times identity)
    dsp = np.where(live[..., None], d1 / raw[..., None], 0.0) * c  # (S, T, 2)
    cross = 2 * (d1[..., 0] * Bv[:, None, 1] - d1[..., 1] * Bv[:, None, 0])
    dcross = np.stack([2 * (c[..., 0] * Bv[:, None, 1] + 2 * d1[..., 1]),
                       -2 * (2 * d1[..., 0] + c[..., 0] * Bv[:, None, 0])], -1)
    curv_t = cross**2 / sp**5
    dcurv = (2 * cross / sp**5)[..., None] * dcross - (5 * cross**2 / sp**6)[..., None] * dsp
    return sp @ w, curv_t @ w, np.einsum("stk,t->sk", dsp, w), np.einsum("stk,t->sk", dcurv, w)


def length_curvature_torch(control, samples: int = 9):
    """(length (N,), integrated squared curvature (N,)) of curves (N, 3, 2), torch,
    differentiable, by the trapezoid rule on ``samples`` parameters."""
    import torch

    # written out (not through derivative()): the same autograd graph, so the same gradient bits
    t = torch.linspace(0, 1, samples, device=control.device, dtype=control.dtype)[:, None, None]
    p0, p1, p2 = control[:, 0], control[:, 1], control[:, 2]
    d1 = 2 * ((p1 - p0)[None] + t * (p2 - 2 * p1 + p0)[None])  # (S, N, 2)
    d2 = 2 * (p2 - 2 * p1 + p0)[None]
    sp = torch.sqrt((d1 * d1).sum(-1) + 1e-8)
    cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
    kappa2 = cross**2 / sp**6
    length = torch.trapezoid(sp, dx=1.0 / (samples - 1), dim=0)
    curv = torch.trapezoid(kappa2 * sp, dx=1.0 / (samples - 1), dim=0)
    return length, curv
