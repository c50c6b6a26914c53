"""The batched fit's closest-point search compiled by numba: :func:`closest_t_ranges`, the
arithmetic of :func:`vectorize.bezier.closest_t_np` (power basis) operation for operation, so
the same bits, without its (N, 11, 2) temporaries and the per-point copies of every curve.

Loaded by :func:`vectorize.fit_paths` for a drawing of many paths (numba's import and cache load
cost more than they save on a small photo). ``tests/vectorize/test_fit_jit.py`` checks the bits.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["closest_t_ranges"]


@njit(cache=True, fastmath=False, nogil=True)
def _closest(ctrl, seg, pts, t0, warm, steps, grid):  # pragma: no cover - compiled
    n = pts.shape[0]
    out = np.empty(n)
    for i in range(n):
        s = seg[i]
        c0x, c0y = ctrl[s, 0, 0], ctrl[s, 0, 1]
        ax, ay = ctrl[s, 1, 0] - c0x, ctrl[s, 1, 1] - c0y
        bx = ctrl[s, 2, 0] - 2 * ctrl[s, 1, 0] + c0x
        by = ctrl[s, 2, 1] - 2 * ctrl[s, 1, 1] + c0y
        px, py = pts[i, 0], pts[i, 1]
        if warm:
            t = t0[i]
        else:  # the first of the coarse samples nearest to the point (numpy's argmin)
            t = grid[0]
            best = np.inf
            for k in range(grid.shape[0]):
                g = grid[k]
                dx = px - (c0x + 2 * g * ax + g * g * bx)
                dy = py - (c0y + 2 * g * ay + g * g * by)
                d = dx * dx + dy * dy
                if d < best:
                    best = d
                    t = g
        for _ in range(steps):  # Newton on (B(t) - p) . B'(t)
            qx = c0x + 2 * t * ax + t * t * bx - px
            qy = c0y + 2 * t * ay + t * t * by - py
            d1x = 2 * (ax + t * bx)
            d1y = 2 * (ay + t * by)
            f = qx * d1x + qy * d1y
            fp = (d1x * d1x + d1y * d1y) + 2 * (qx * bx + qy * by)
            x = t - f / (fp if abs(fp) > 1e-12 else 1e-12)
            t = 0.0 if x < 0 else (1.0 if x > 1 else x)
        out[i] = t
    return out


def closest_t_ranges(ctrl, seg, pts, t=None, *, steps: int = 3, grid=None) -> np.ndarray:
    """``bezier.closest_t_np(ctrl[seg], pts, t, steps=steps)``, compiled: the closest
    parameter (N,) of each point (N, 2) on its curve ``ctrl[seg[i]]`` (ctrl (S, 3, 2))."""
    from .bezier import _GRID

    ctrl = np.ascontiguousarray(ctrl, np.float64)
    pts = np.ascontiguousarray(pts, np.float64)
    seg = np.ascontiguousarray(seg, np.int64)
    warm = t is not None
    t0 = np.ascontiguousarray(t, np.float64) if warm else np.empty(0)
    return _closest(ctrl, seg, pts, t0, warm, int(steps), _GRID if grid is None else grid)
