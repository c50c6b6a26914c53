"""Pen-order local search: 2-opt with path reversal and Or-opt, over the whole drawing, to a
local optimum.

The drawing is an open path through chains: each chain is drawn forwards or reversed, and the
pen-up travel is the sum of the moves from one chain's pen-up end to the next chain's pen-down
end (from ``start`` to the first). Chain ends are numbered ``0..n-1`` (starts), ``n..2n-1``
(ends) and ``2n`` (the start point). ``nb[e]`` lists the nearest chain ends of end ``e``.

* 2-opt: reverse the run of positions ``i..j`` (the order of the chains and each chain's
  direction); only the two moves at its borders change. Candidates: ``j`` whose pen-up end is
  near the pen-up end before ``i``, or whose following pen-down end is near ``i``'s pen-down
  end (neighbour lists); the best improving candidate is applied.
* Or-opt: move a run of 1..``max_len`` chains, kept or reversed, into the gap next to one of
  the nearest chain ends of its first or last end; "don't look" bits (a queue of positions
  whose neighbourhood changed).

The two alternate until neither shortens the travel or ``max_evals`` candidate moves have been
scored: a count of work, not a clock, so the same strokes always give the same order.

The kernels are plain Python written for numba: with numba installed they are compiled (cached
on disk) for drawings of ``PYTHON_BELOW`` chains or more; otherwise the same code runs on Python
lists, slower, with the same arithmetic (no fast-math) and so the same order.

The stroke-set side comes first in this file: :func:`order_chains` (greedy nearest end,
:func:`_greedy`, then :func:`local_search`, then the strokes permuted by :func:`_reordered`),
:func:`pen_travel` and :func:`chain_ends`; the kernels follow.
"""

from __future__ import annotations

import math

import numpy as np

from ._strokes import StrokeSet

__all__ = ["order_chains", "pen_travel", "chain_ends", "local_search"]

if __name__.endswith("._order_jit"):  # this file loaded a second time, by _compiled(): numba
    from numba import njit as _njit

    _jit = _njit(cache=True, fastmath=False, nogil=True)
else:
    def _jit(f):
        return f

#: below this many chains the plain-Python kernels run (numba's import and cache load cost more)
PYTHON_BELOW = 150


# --------------------------------------------------------------------------------------------
# stroke sets: chain ends, pen travel, the order
# --------------------------------------------------------------------------------------------

def chain_ends(s: StrokeSet):
    """(chains, (n, 2) start points, (n, 2) end points) of the chains of ``s``."""
    chains = s.chains()
    starts = np.array([s.control[c[0], 0] for c in chains]) if chains else np.zeros((0, 2))
    ends = np.array([s.control[c[-1], 2] for c in chains]) if chains else np.zeros((0, 2))
    return chains, starts, ends


def pen_travel(strokes: StrokeSet, order=None, reverse=None, start=(0.0, 0.0)) -> float:
    """Total pen-up distance (px) drawing the chains in ``order`` (default: as stored)."""
    chains, starts, ends = chain_ends(strokes)
    if not chains:
        return 0.0
    order = np.arange(len(chains)) if order is None else np.asarray(order)
    rev = np.zeros(len(order), bool) if reverse is None else np.asarray(reverse, bool)
    down = np.where(rev[:, None], ends[order], starts[order])
    up = np.where(rev[:, None], starts[order], ends[order])
    prev = np.vstack([np.asarray(start, np.float64)[None], up[:-1]])
    d = down - prev
    return float(np.hypot(d[..., 0], d[..., 1]).sum())


def order_chains(strokes: StrokeSet, *, start=(0.0, 0.0), two_opt: bool = True, or_opt: bool = True,
                 max_evals: int = 30_000_000) -> tuple[StrokeSet, dict]:
    """Reorder (and reverse) chains to shorten pen-up travel from ``start`` (where a plotter's
    pen waits): greedy nearest end, then a local search over the whole drawing to a local
    optimum (:func:`local_search`): 2-opt with path reversal (every run scored up to 1 000
    chains, neighbour lists of the 40 nearest chain ends above) alternating with Or-opt (a run
    of 1-8 chains moved, reversed or not, next to one of its ends' 40 nearest chain ends).

    ``two_opt=False`` keeps the greedy order; ``or_opt=False`` runs 2-opt alone. ``max_evals``
    bounds the candidate moves scored (a count of work, not a clock: the same strokes give the
    same order on any machine, with or without numba, so the SVG stays byte-stable).

    Returns:
        (reordered strokes, {"travel_before": px, "travel_after": px, "evaluations": n}).
    """
    chains, starts, ends = chain_ends(strokes)
    before = pen_travel(strokes, start=start)
    if len(chains) < 2:
        return strokes, {"travel_before": before, "travel_after": before, "evaluations": 0}
    order, rev = _greedy(starts, ends, np.asarray(start, np.float64))
    evals = 0
    if two_opt:
        order, rev, evals = local_search(order, rev, starts, ends, start, max_evals=int(max_evals),
                                         max_len=8 if or_opt else 0)
    out = _reordered(strokes, chains, order, rev)
    return out, {"travel_before": before, "travel_after": pen_travel(out, start=start), "evaluations": evals}


def _reordered(strokes: StrokeSet, chains, order, rev) -> StrokeSet:
    """The strokes in one permutation: chains in ``order``, reversed chains backwards (their
    strokes in reverse and each stroke's ends swapped); chain ``g`` of the order is group ``g``."""
    perm, flip, grp = [], [], []
    for g, (i, r) in enumerate(zip(order, rev)):
        idx = np.asarray(chains[i])
        perm.append(idx[::-1] if r else idx)
        flip.append(np.full(len(idx), bool(r)))
        grp.append(np.full(len(idx), g, np.int64))
    perm, flip = np.concatenate(perm), np.concatenate(flip)
    ctrl = strokes.control[perm].copy()
    ctrl[flip] = ctrl[flip][:, ::-1]
    rad, opa = strokes.radius[perm].copy(), strokes.opacity[perm].copy()
    rad[flip], opa[flip] = rad[flip][:, ::-1], opa[flip][:, ::-1]
    return StrokeSet(ctrl, rad, opa, strokes.color[perm], np.concatenate(grp), dict(strokes.meta),
                     strokes.layer[perm])


def _greedy(starts, ends, pos):
    """Nearest free chain end next (a k-d tree over all ends; ties: the lower chain, starts first)."""
    from scipy.spatial import cKDTree

    n = len(starts)
    pts = np.concatenate([starts, ends])
    tree = cKDTree(pts)
    left = np.ones(n, bool)
    order, rev = [], []
    for _ in range(n):
        k = 16
        while True:
            kk = min(k, 2 * n)
            d, e = tree.query(pos, kk)
            d, e = np.atleast_1d(d), np.atleast_1d(e)
            ok = left[e % n]
            if ok.any() or kk == 2 * n:
                break
            k *= 4
        d, e = d[ok], e[ok]
        best = d.min()
        cand = e[d <= best + 1e-9]
        # deterministic tie-break: lowest chain, its start before its end
        c = int(min(cand, key=lambda x: (x % n, x >= n)))
        i, r = c % n, c >= n
        order.append(i)
        rev.append(bool(r))
        left[i] = False
        pos = starts[i] if r else ends[i]
    return order, rev


# --------------------------------------------------------------------------------------------
# the kernels
# --------------------------------------------------------------------------------------------


def have_numba() -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):  # sys.modules["numba"] = None
        return False


_COMPILED = []
_LOCK = __import__("threading").Lock()


def _compiled():
    """This module's kernels compiled by numba (this file imported again under another name)."""
    with _LOCK:
        if not _COMPILED:
            import importlib.util
            import sys

            name = __name__.rsplit(".", 1)[0] + "._order_jit"
            spec = importlib.util.spec_from_file_location(name, __file__)
            mod = importlib.util.module_from_spec(spec)
            sys.modules[name] = mod
            spec.loader.exec_module(mod)
            _COMPILED.append(mod)
    return _COMPILED[0]


_EPS = 1e-9


@_jit
def _dist(X, Y, a, b):
    dx = X[a] - X[b]
    dy = Y[a] - Y[b]
    return math.sqrt(dx * dx + dy * dy)


@_jit
def _up(order, rev, n, q):
    """Pen-up end of position q (the start point for q = -1)."""
    if q < 0:
        return 2 * n
    return order[q] + n * (1 - rev[q])


@_jit
def _down(order, rev, n, q):
    return order[q] + n * rev[q]


@_jit
def _reverse(order, rev, pos, i, j):
    while i < j:
        ci, cj = order[i], order[j]
        ri, rj = rev[i], rev[j]
        order[i], order[j] = cj, ci
        rev[i], rev[j] = 1 - rj, 1 - ri
        pos[cj], pos[ci] = i, j
        i += 1
        j -= 1
    if i == j:
        rev[i] = 1 - rev[i]


@_jit
def _gain2(X, Y, order, rev, n, j, a, di, d_in):
    uj = _up(order, rev, n, j)
    if j + 1 < n:
        dn = _down(order, rev, n, j + 1)
        return d_in + _dist(X, Y, uj, dn) - _dist(X, Y, a, uj) - _dist(X, Y, di, dn)
    return d_in - _dist(X, Y, a, uj)


@_jit
def _two_opt_pass(X, Y, nb, K, order, rev, pos, n, full, budget):
    """One sweep of 2-opt moves over every position; returns (gain, evaluations). With
    ``full`` every run i..j is scored, else only the neighbour-list candidates."""
    total = 0.0
    evals = 0
    i = 0
    tries = 0
    while i < n:
        if evals >= budget:
            break
        a = _up(order, rev, n, i - 1)
        di = _down(order, rev, n, i)
        d_in = _dist(X, Y, a, di)
        if d_in < _EPS:
            i += 1
            tries = 0
            continue
        best_g = _EPS
        best_j = -1
        if full:
            for j in range(i, n):
                evals += 1
                g = _gain2(X, Y, order, rev, n, j, a, di, d_in)
                if g > best_g:
                    best_g = g
                    best_j = j
        else:
            for side in range(2):
                src = a if side == 0 else di
                for t in range(K):
                    e = nb[src * K + t]
                    if e >= 2 * n:
                        continue
                    q = pos[e % n]
                    if side == 0:  # new move a -> U(j): e is the pen-up end of j
                        j = q
                        if _up(order, rev, n, j) != e:
                            continue
                    else:  # new move D(i) -> D(j + 1): e is the pen-down end of j + 1
                        if _down(order, rev, n, q) != e:
                            continue
                        j = q - 1
                    if j < i:
                        continue
                    evals += 1
                    g = _gain2(X, Y, order, rev, n, j, a, di, d_in)
                    if g > best_g:
                        best_g = g
                        best_j = j
        if best_j >= 0 and tries < 8:
            _reverse(order, rev, pos, i, best_j)
            total += best_g
            tries += 1  # look at position i again: its pen-down end changed
        else:
            i += 1
            tries = 0
    return total, evals


@_jit
def _move_run(order, rev, pos, tmp_o, tmp_r, i, j, p, flip):
    """Move positions i..j (reversed if flip) into the gap after position p (p < i - 1 or p > j)."""
    L = j - i + 1
    for t in range(L):
        s = j - t if flip else i + t
        tmp_o[t] = order[s]
        tmp_r[t] = (1 - rev[s]) if flip else rev[s]
    if p < i:  # shift p+1..i-1 right by L, the run goes to p+1
        for q in range(i - 1, p, -1):
            order[q + L] = order[q]
            rev[q + L] = rev[q]
        lo = p + 1
    else:  # shift j+1..p left by L, the run goes to p-L+1
        for q in range(j + 1, p + 1):
            order[q - L] = order[q]
            rev[q - L] = rev[q]
        lo = p - L + 1
    for t in range(L):
        order[lo + t] = tmp_o[t]
        rev[lo + t] = tmp_r[t]
    a, b = (p + 1, j) if p < i else (i, p)
    for q in range(a, b + 1):
        pos[order[q]] = q
    return a, b


@_jit
def _or_opt(X, Y, nb, K, order, rev, pos, n, max_len, budget, queue, queued, tmp_o, tmp_r):
    """Or-opt with a queue of chains to look at; returns (gain, evaluations)."""
    total = 0.0
    evals = 0
    head = 0
    size = 0
    for q in range(n):  # look at every chain once, in drawing order
        queue[q] = order[q]
        queued[order[q]] = 1
    size = n
    while size > 0:
        if evals >= budget:
            break
        c = queue[head]
        head = (head + 1) % n
        size -= 1
        queued[c] = 0
        i0 = pos[c]
        best_g = _EPS
        bi = bj = bp = -1
        bflip = 0
        for L in range(1, max_len + 1):
            for side in range(1 if L == 1 else 2):
                i = i0 if side == 0 else i0 - L + 1
                j = i + L - 1
                if i < 0 or j >= n:
                    continue
                pu = _up(order, rev, n, i - 1)
                ai = _down(order, rev, n, i)
                bjn = _up(order, rev, n, j)
                if j + 1 < n:
                    nx = _down(order, rev, n, j + 1)
                    g_rem = _dist(X, Y, pu, ai) + _dist(X, Y, bjn, nx) - _dist(X, Y, pu, nx)
                else:
                    g_rem = _dist(X, Y, pu, ai)
                if g_rem <= _EPS:
                    continue
                for end in range(2):
                    src = ai if end == 0 else bjn
                    for t in range(K):
                        e = nb[src * K + t]
                        if e == 2 * n:
                            p = -1
                        else:
                            q = pos[e % n]
                            if _up(order, rev, n, q) == e:
                                p = q  # the gap after q
                            else:
                                p = q - 1  # the gap before q
                        if i - 1 <= p <= j:
                            continue
                        evals += 1
                        left = _up(order, rev, n, p)
                        if p + 1 < n:
                            right = _down(order, rev, n, p + 1)
                            base = _dist(X, Y, left, right)
                        else:
                            right = -1
                            base = 0.0
                        for flip in range(2):
                            ent = bjn if flip else ai
                            ext = ai if flip else bjn
                            add = _dist(X, Y, left, ent) - base
                            if right >= 0:
                                add += _dist(X, Y, ext, right)
                            g = g_rem - add
                            if g > best_g:
                                best_g = g
                                bi, bj, bp, bflip = i, j, p, flip
            if bi >= 0:
                break
        if bi < 0:
            continue
        a, b = _move_run(order, rev, pos, tmp_o, tmp_r, bi, bj, bp, bflip)
        total += best_g
        # look again at the chains around the old and the new place
        for q in (bi - 1, bi, a - 1, a, b, b + 1, bj + 1):
            if 0 <= q < n:
                cq = order[q]
                if queued[cq] == 0:
                    queued[cq] = 1
                    queue[(head + size) % n] = cq
                    size += 1
    return total, evals


@_jit
def _search(X, Y, nb, K, order, rev, pos, n, full, max_len, max_evals, max_rounds, queue, queued, tmp_o, tmp_r):
    evals = 0
    for _ in range(max_rounds):
        g1, e1 = _two_opt_pass(X, Y, nb, K, order, rev, pos, n, full, max_evals - evals)
        evals += e1
        if evals >= max_evals:
            break
        g2, e2 = _or_opt(X, Y, nb, K, order, rev, pos, n, max_len, max_evals - evals, queue, queued, tmp_o, tmp_r)
        evals += e2
        if evals >= max_evals or g1 + g2 <= _EPS:
            break
    return evals


def local_search(order, rev, starts, ends, start, *, k: int = 40, max_len: int = 8,
                 max_evals: int = 30_000_000, max_rounds: int = 200, full_below: int = 1000):
    """Improve (order, rev) from greedy to a local optimum; returns (order, rev, evaluations).

    ``max_len`` = 0 turns Or-opt off; 2-opt scores every run when there are at most
    ``full_below`` chains, else the ``k``-nearest-end candidates."""
    from scipy.spatial import cKDTree

    n = len(order)
    pts = np.concatenate([starts, ends, np.asarray(start, np.float64).reshape(1, 2)]).astype(np.float64)
    K = int(min(k, 2 * n))
    _, nb = cKDTree(pts).query(pts, K + 1)
    nb = np.asarray(nb, np.int64).reshape(len(pts), K + 1)
    # drop each end itself (the nearest, or tied with it), keep K neighbours
    own = nb == np.arange(len(pts))[:, None]
    keep = np.where(own.any(1)[:, None], ~own, np.arange(K + 1)[None] < K)
    nb = nb[keep].reshape(len(pts), K)
    order = np.asarray(order, np.int64)
    rev = np.asarray(rev, np.int64)
    pos = np.empty(n, np.int64)
    pos[order] = np.arange(n)
    X, Y = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
    flat = np.ascontiguousarray(nb.reshape(-1))
    bufs = [np.zeros(n, np.int64), np.zeros(n, np.int64), np.zeros(max_len, np.int64), np.zeros(max_len, np.int64)]
    args = [X, Y, flat, K, order, rev, pos, n, int(n <= full_below), int(max_len), int(max_evals), int(max_rounds)]
    if n >= PYTHON_BELOW and have_numba():
        evals = _compiled()._search(*args, *bufs)
        return order.tolist(), [bool(r) for r in rev], int(evals)
    # plain Python on lists: the same code, the same arithmetic
    L = [a.tolist() if isinstance(a, np.ndarray) else a for a in args]
    B = [b.tolist() for b in bufs]
    evals = _search(*L, *B)
    return L[4], [bool(r) for r in L[5]], int(evals)
