"""The edge tangent flow's smoothing passes as compiled kernels (numba, parallel over rows).

Each pass is the same sum, in the same order and in float32, as the vectorised pass of
:func:`filters.edge_tangent_flow` (``sum_d dot(t(x), t(y_d)) / (1 + exp(-2 eta (g(y_d) - g(x)))) t(y_d)``
over the offsets ``d = -r..r`` along one axis, the image's edge values beyond its border), one
pixel at a time instead of one offset at a time: no temporaries, one read of each neighbour.
On the photos of ``tests/filters/test_etf_kernels.py`` the two give the same bits.

Imported only when :func:`filters._fdog.edge_tangent_flow` chooses it (numba's import and cache
load cost about as much as the whole flow of a 0.25 MP photo).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True, fastmath=False, nogil=True)
def etf_rows(tx, ty, g, r, eta2):  # pragma: no cover - compiled
    """The horizontal pass: offsets along each row."""
    h, w = tx.shape
    ax = np.empty_like(tx)
    ay = np.empty_like(ty)
    one = np.float32(1.0)
    for i in prange(h):
        for j in range(w):
            txi = tx[i, j]
            tyi = ty[i, j]
            gi = g[i, j]
            sx = np.float32(0.0)
            sy = np.float32(0.0)
            for d in range(-r, r + 1):
                jj = min(max(j + d, 0), w - 1)
                yx = tx[i, jj]
                yy = ty[i, jj]
                wgt = (txi * yx + tyi * yy) / (one + np.exp(-eta2 * (g[i, jj] - gi)))
                sx = sx + wgt * yx
                sy = sy + wgt * yy
            ax[i, j] = sx
            ay[i, j] = sy
    return ax, ay


@njit(parallel=True, cache=True, fastmath=False, nogil=True)
def etf_cols(tx, ty, g, r, eta2):  # pragma: no cover - compiled
    """The vertical pass: offsets along each column (rows read whole, in order)."""
    h, w = tx.shape
    ax = np.zeros_like(tx)
    ay = np.zeros_like(ty)
    one = np.float32(1.0)
    for i in prange(h):
        for d in range(-r, r + 1):
            ii = min(max(i + d, 0), h - 1)
            for j in range(w):
                yx = tx[ii, j]
                yy = ty[ii, j]
                wgt = (tx[i, j] * yx + ty[i, j] * yy) / (one + np.exp(-eta2 * (g[ii, j] - g[i, j])))
                ax[i, j] = ax[i, j] + wgt * yx
                ay[i, j] = ay[i, j] + wgt * yy
    return ax, ay
