"""The stroke graph's walk compiled by numba: :func:`walk_flat`, the steps of
:func:`vectorize._trace._walk_graph` in the same order (the same edges, the same pixels, the
same junction labels), over flat arrays instead of Python sets and dicts.

Loaded by :func:`vectorize.trace_paths` for a large skeleton (numba's import and cache load
cost more than they save on a small photo) or when numba is already imported.
``tests/vectorize/test_trace_jit.py`` checks the edges against the Python walk.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["walk_flat"]


@njit(cache=True, nogil=True)
def _loops(on, node, visited, offs, pix, m, starts, ea, eb, ne):  # pragma: no cover - compiled
    """The loops without nodes, from the lowest flat index, appended after the edges."""
    for start in range(on.shape[0]):  # loops without nodes, from the lowest flat index
        if on[start] == 0 or node[start] or visited[start]:
            continue
        s = m
        pix[m] = start
        m += 1
        visited[start] = 1
        cur = start
        while True:
            nxt = -1
            for kk in range(8):
                q = cur + offs[kk]
                if on[q] and node[q] == 0 and visited[q] == 0:
                    nxt = q
                    break
            if nxt < 0:
                break
            visited[nxt] = 1
            pix[m] = nxt
            m += 1
            cur = nxt
        if m - s > 2:
            pix[m] = pix[s]
            m += 1
        starts[ne] = s
        ea[ne] = -1
        eb[ne] = -1
        ne += 1
    return m, ne


@njit(cache=True, nogil=True)
def _walk(on, node, jl, node_flat, W):  # pragma: no cover - compiled
    n_on = 0
    for i in range(on.shape[0]):
        n_on += on[i]
    n_node = node_flat.shape[0]
    offs = np.array([-W - 1, -W, -W + 1, -1, 1, W - 1, W, W + 1], np.int64)
    visited = np.zeros(on.shape[0], np.uint8)
    used = np.zeros(on.shape[0], np.uint8)  # bit k at p: the step p -> p + offs[k] is taken
    # every non-node pixel joins at most one path; each edge adds at most its two end nodes
    # and each loop its closing pixel, and a node starts at most 8 edges
    pix = np.empty(3 * n_on + 24 * n_node + 16, np.int64)
    n_edges = 8 * n_node + n_on + 1
    starts = np.empty(n_edges + 1, np.int64)
    ea = np.empty(n_edges, np.int64)
    eb = np.empty(n_edges, np.int64)
    ne = 0
    m = 0
    for i in range(n_node):
        p0 = node_flat[i]
        for k in range(8):
            p1 = p0 + offs[k]
            if on[p1] == 0 or (used[p0] >> k) & 1:
                continue
            if node[p1]:
                if jl[p1] == jl[p0]:
                    continue  # inside one junction cluster
                used[p0] |= np.uint8(1 << k)
                used[p1] |= np.uint8(1 << (7 - k))
                starts[ne] = m
                pix[m] = p0
                pix[m + 1] = p1
                m += 2
                ea[ne] = jl[p0]
                eb[ne] = jl[p1]
                ne += 1
                continue
            if visited[p1]:
                continue
            s = m
            pix[m] = p0
            pix[m + 1] = p1
            m += 2
            visited[p1] = 1
            prev, cur = p0, p1
            end_label = 0
            while True:
                nxt = -1
                nk = -1
                lo = max(s, m - 3)  # the last three pixels of the path
                for kk in range(8):
                    q = cur + offs[kk]
                    if on[q] == 0 or q == prev:
                        continue
                    recent = False
                    for j in range(lo, m):
                        if pix[j] == q:
                            recent = True
                            break
                    if recent:
                        continue
                    if node[q]:
                        if nxt < 0 or node[nxt] == 0:
                            nxt, nk = q, kk
                        continue
                    if visited[q] == 0 and nxt < 0:
                        nxt, nk = q, kk
                if nxt < 0:
                    break
                pix[m] = nxt
                m += 1
                if node[nxt]:
                    end_label = jl[nxt]
                    used[nxt] |= np.uint8(1 << (7 - nk))  # the step nxt -> cur
                    break
                visited[nxt] = 1
                prev, cur = cur, nxt
            used[p0] |= np.uint8(1 << k)
            starts[ne] = s
            ea[ne] = jl[p0]
            eb[ne] = end_label
            ne += 1
    m, ne = _loops(on, node, visited, offs, pix, m, starts, ea, eb, ne)
    starts[ne] = m
    return pix[:m], starts[: ne + 1], ea[:ne], eb[:ne]


def walk_flat(pad: np.ndarray, node_m: np.ndarray, jl_img: np.ndarray):
    """The stroke graph's edges of a skeleton padded by one pixel (``pad``), its node mask
    ``node_m`` and junction labels ``jl_img`` (all (H + 2, W + 2)): (flat pixel indices of
    every edge, concatenated; edge starts (E + 1,); start labels (E,); end labels (E,)), the
    edges of :func:`vectorize._trace._walk_graph` in its order."""
    W = pad.shape[1]
    on = np.ascontiguousarray(pad, np.uint8).ravel()
    node = np.ascontiguousarray(node_m, np.uint8).ravel()
    jl = np.ascontiguousarray(jl_img, np.int64).ravel()
    return _walk(on, node, jl, np.flatnonzero(node).astype(np.int64), np.int64(W))
