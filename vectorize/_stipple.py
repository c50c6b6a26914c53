"""Tone as stipples: weighted Voronoi stippling (Secord 2002) and a single-line (TSP) variant.

Dots are placed where the tone has ink, denser where it is darker, then spread evenly by
weighted Lloyd relaxation (each dot moved to the ink-weighted centroid of its Voronoi cell);
each dot becomes one tiny straight quadratic Bézier (a pen can plot it; SVG tools keep it, a
zero-length one they may drop) in its own chain on the tone layer (``layer`` 3). With
``tsp=True`` one continuous pen-down path visits every dot instead (:func:`tsp_order`: a
nearest-neighbour tour improved by 2-opt and Or-opt, the kernels of :mod:`vectorize._order`).

The dot-count law: the darkest tone (1) gets dots ``spacing`` px apart in a hexagonal packing,
whose density is ``1 / (HEX * spacing**2)`` dots per px² with ``HEX = sqrt(3) / 2``; the
density follows the tone, so ``n_dots = round(sum(tone) / (HEX * spacing**2))``. Because the
relaxed dots barely overlap, the ink coverage then follows the tone linearly (a dot's ink area
times the density), which :func:`stipple_tone_error` measures.

Reference: A. Secord, "Weighted Voronoi Stippling", NPAR 2002, pp. 37-43.
doi:10.1145/508530.508537. The single-line variant: R. Bosch, A. Herman, "Continuous line
drawings via the traveling salesman problem", Operations Research Letters 32 (2004).
"""

from __future__ import annotations

import math

import numpy as np

from sketchcore.checks import check_int, check_range, check_seed, check_sigma

from ._strokes import StrokeSet

__all__ = ["stipple", "stipple_points", "tsp_order", "stipple_tone_error", "pen_up_travel",
           "HEX", "DEFAULT_SPACING", "PEN_STIPPLE_DARKEST", "PEN_LINE_DARKEST", "DOT_LENGTH"]

#: area per dot of a hexagonal packing with unit spacing (sqrt(3) / 2): the constant ``c`` of
#: the dot-count law ``n = sum(tone) / (c * spacing**2)``
HEX = math.sqrt(3.0) / 2.0
#: spacing (px) of the dots at the darkest tone when neither ``n_dots``, ``spacing`` nor ``pen``
#: is given
DEFAULT_SPACING = 3.0
#: with a pen, the spacing is chosen so that the darkest tone gets this mean ink coverage by
#: the dot-count law (the segment counted; 0.907 would be touching discs). 0.85 since
#: 2026-12-25: at 0.6 the dots drew every tone 0.6 times as dark (mean ink 0.12 for a tone of
#: 0.22, tone MAE 0.092-0.098 on three photos; now 0.046-0.054, for 40% more dots;
#: ``benchmarks/bench_tone_strokes.py --kinds stipple``, docs/plotter.md)
PEN_STIPPLE_DARKEST = 0.85
#: the same for one line through the stipples (``tsp=True``): the line between the dots adds
#: its own ink, so fewer dots (0.85 drew it darker than the tone: MAE 0.069-0.091 against
#: 0.060-0.071 at 0.6)
PEN_LINE_DARKEST = 0.6
#: length of a dot's straight segment as a fraction of ``dot_size`` (its round caps add the
#: radius at each end, so a dot's footprint is 1.5 x 1 ``dot_size`` with the default radius)
DOT_LENGTH = 0.5
#: weighted grid samples wanted in a cell of the darkest tone on the fine grid (the last
#: :data:`FINE_ITERATIONS` Lloyd steps) and on the coarse grid (the steps before): the pixel
#: grid is supersampled (each pixel split into f x f equal samples, f <= :data:`MAX_SUPERSAMPLE`)
#: or area-averaged down (coarse grid only) to get them
FINE_SAMPLES = 16
COARSE_SAMPLES = 8
FINE_ITERATIONS = 10
MAX_SUPERSAMPLE = 4
#: at most this many grid samples (the grid is area-averaged down further above it)
MAX_GRID = 2 ** 21
#: Lloyd relaxation stops early once no dot moves more than this (px)
MOVE_TOL = 1e-3


# --------------------------------------------------------------------------------------------
# checks
# --------------------------------------------------------------------------------------------

def _check_tone(tone) -> np.ndarray:
    a = np.asarray(tone)
    if a.ndim != 2 or a.size == 0 or not np.issubdtype(a.dtype, np.floating):
        raise ValueError(f"tone must be a float array (H, W) of ink in [0, 1], got {a.dtype} {a.shape}")
    lo, hi = float(a.min()), float(a.max())
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError("tone contains NaN or infinite values")
    if lo < -1e-4 or hi > 1 + 1e-4:
        raise ValueError(f"tone values must lie in [0, 1] (ink), got range [{lo:.4g}, {hi:.4g}]")
    return np.clip(a.astype(np.float32), 0.0, 1.0)


def _check_points(points) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or infinite values")
    return p


def _pen_spacing(pen: float, dot_size: float, darkest: float = PEN_STIPPLE_DARKEST) -> float:
    """Darkest-tone spacing for dots of a pen ``pen`` px wide: the dot's ink (a disc of the pen
    plus its segment, ``pi r^2 + 2 r L``) over the hexagonal cell area ``HEX s^2`` equals
    ``darkest``; at least 0.5 px."""
    r, length = pen / 2.0, DOT_LENGTH * dot_size
    area = math.pi * r * r + 2.0 * r * length
    return max(0.5, math.sqrt(area / (darkest * HEX)))


def _dot_count(tone, n_dots, spacing, pen, dot_size, max_dots, darkest=PEN_STIPPLE_DARKEST):
    """(n, spacing at the darkest tone) from ``n_dots`` or ``spacing`` or the pen or the default."""
    if n_dots is not None and spacing is not None:
        raise ValueError("give n_dots or spacing, not both")
    max_dots = check_int(max_dots, "max_dots", 1)
    ink = float(tone.sum(dtype=np.float64))
    if n_dots is not None:
        n = check_int(n_dots, "n_dots", 0)
        s = math.sqrt(ink / (HEX * n)) if n and ink else float("nan")
    else:
        if spacing is not None:
            s = check_range(spacing, "spacing", 0.5, 1e4)
        elif pen is not None:
            s = _pen_spacing(pen, dot_size, darkest)
        else:
            s = DEFAULT_SPACING
        n = int(round(ink / (HEX * s * s)))
    if n > max_dots:
        raise ValueError(f"the tone asks for {n} dots, more than max_dots = {max_dots}: pass a larger "
                         f"spacing (now {s:.3g} px), a smaller n_dots or a larger max_dots")
    return (n if ink > 0 else 0), s


# --------------------------------------------------------------------------------------------
# weighted Voronoi stippling
# --------------------------------------------------------------------------------------------

def _grid(tone, cell_px, samples, coarsen):
    """The weighted samples of the relaxation: (M, 2) positions in image px and (M,) weights,
    only where the tone has ink. The pixel grid, resampled by f per side so that a cell of
    ``cell_px`` px² holds about ``samples`` samples: f > 1 is rounded up to an integer and
    splits each pixel into f x f equal samples (exact, no ink leaks into white pixels), f < 1
    (only where ``coarsen``) area-averages (``cv2.INTER_AREA``); at most ``MAX_GRID`` samples."""
    import cv2

    h, w = tone.shape
    f = math.sqrt(samples / max(cell_px, 1e-9))
    f = min(f if coarsen else max(f, 1.0), math.sqrt(MAX_GRID / (h * w)))
    if f > 1:
        f = min(MAX_SUPERSAMPLE, math.ceil(f - 1e-9))
        g = np.repeat(np.repeat(tone, f, 0), f, 1) if f > 1 else tone
    elif f < 1:
        g = cv2.resize(tone, (max(1, round(w * f)), max(1, round(h * f))), interpolation=cv2.INTER_AREA)
    else:
        g = tone
    gh, gw = g.shape
    iy, ix = np.nonzero(g > 0)
    xy = np.stack([(ix + 0.5) * (w / gw), (iy + 0.5) * (h / gh)], 1)
    return xy, g[iy, ix].astype(np.float64)


def _initial(tone, n, gen) -> np.ndarray:
    """``n`` points drawn from the tone as a density (inverse CDF over the pixels, then uniform
    inside the pixel): (n, 2) float64."""
    cdf = np.cumsum(tone.ravel(), dtype=np.float64)
    idx = np.searchsorted(cdf, gen.random(n) * cdf[-1], side="right")
    idx = np.minimum(idx, cdf.size - 1)
    iy, ix = np.divmod(idx, tone.shape[1])
    return np.stack([ix, iy], 1) + gen.random((n, 2))


def _lloyd(points, xy, w, iterations):
    """Weighted Lloyd relaxation on one grid: (points, cell weights of the last assignment);
    stops early when no dot moves more than ``MOVE_TOL``."""
    from scipy.spatial import cKDTree

    wx, wy = w * xy[:, 0], w * xy[:, 1]
    cell = None
    n = len(points)
    for _ in range(iterations):
        _, lab = cKDTree(points).query(xy, k=1, workers=-1)
        cell = np.bincount(lab, weights=w, minlength=n)
        ok = cell > 0
        new = points.copy()
        new[ok, 0] = np.bincount(lab, weights=wx, minlength=n)[ok] / cell[ok]
        new[ok, 1] = np.bincount(lab, weights=wy, minlength=n)[ok] / cell[ok]
        moved = float(np.abs(new - points).max())
        points = new
        if moved < MOVE_TOL:
            break
    return points, cell


def _stipple_points(tone, n, iterations, gen):
    """Initial sample, then coarse-grid and fine-grid Lloyd steps; dots without ink dropped."""
    if n == 0:
        return np.zeros((0, 2))
    pts = _initial(tone, n, gen)
    if not iterations:
        return pts
    # a dot's cell where the tone is darkest, px² (the smallest cells)
    cell_px = float(tone.sum(dtype=np.float64)) / n / float(tone.max())
    fine = min(FINE_ITERATIONS, iterations)
    if iterations > fine:
        pts, _ = _lloyd(pts, *_grid(tone, cell_px, COARSE_SAMPLES, True), iterations - fine)
    pts, cell = _lloyd(pts, *_grid(tone, cell_px, FINE_SAMPLES, False), fine)
    return pts[cell > 0]


def stipple_points(tone: np.ndarray, *, n_dots: int | None = None, spacing: float | None = None,
                   iterations: int = 20, rng=0, max_dots: int = 100_000) -> np.ndarray:
    """Dot positions of a weighted Voronoi stippling of ``tone`` (Secord 2002).

    The initial dots are drawn from the tone as a density (inverse-CDF sampling over the
    pixels, uniform inside a pixel, from ``numpy.random.default_rng(rng)``), then ``iterations``
    steps of weighted Lloyd relaxation move each dot to the tone-weighted centroid of its
    Voronoi cell. The cells are found with a k-d tree (``scipy.spatial.cKDTree``) over the
    centres of the inked samples of a grid: the last 10 steps on a fine grid, whose cells at the
    darkest tone hold about 16 samples (the pixel grid, or each pixel split into f x f equal
    samples, f <= 4, when the dots are closer than about 4 px), the steps before on a coarse
    one with about 8 (area-averaged down where the dots are far apart); at most 2**21
    samples. Each grid stage stops early when no dot moves more than 0.001 px. A dot whose
    cell holds no ink stays where it is and is dropped at the end (so slightly fewer than
    ``n_dots`` may come back; the dots always lie inside the convex hull of the inked pixels).

    Args:
        tone: float (H, W) ink in [0, 1] (1 = full ink), e.g. :func:`filters.tone_map`.
        n_dots: number of dots (integer >= 0); default from ``spacing`` by the dot-count law
            ``round(sum(tone) / (HEX * spacing**2))``, ``HEX = sqrt(3) / 2`` (module docstring).
        spacing: distance (px, >= 0.5) between dots where the tone is 1; default
            :data:`DEFAULT_SPACING` (3 px). Give ``n_dots`` or ``spacing``, not both.
        iterations: Lloyd steps, integer in [0, 200] (0: the random sample itself).
        rng: seed (integer) or ``numpy.random.Generator``.
        max_dots: a tone that asks for more dots raises ``ValueError`` (no silent clamp).

    Returns:
        (n, 2) float64 dot centres in px (x right, y down, origin at the top-left corner);
        (0, 2) for a white tone.

    Example:
        >>> import numpy as np
        >>> p = stipple_points(np.full((30, 30), 0.5, np.float32), spacing=3.0)
        >>> p.shape[1], bool(abs(len(p) - 900 * 0.5 / (HEX * 9)) <= 1)
        (2, True)
    """
    tone = _check_tone(tone)
    iterations = check_int(iterations, "iterations", 0, 200)
    gen = np.random.default_rng(check_seed(rng, "rng"))
    n, _ = _dot_count(tone, n_dots, spacing, None, 1.0, max_dots)
    return _stipple_points(tone, n, iterations, gen)


# --------------------------------------------------------------------------------------------
# strokes
# --------------------------------------------------------------------------------------------

def _hilbert_order(points, size) -> np.ndarray:
    """Indices of ``points`` along a Hilbert curve over a square of side ``size`` px (2**16
    cells a side), from the top-left corner: a cheap pen order with short pen-up moves."""
    m = 1 << 16
    q = np.clip((points / max(size, 1e-9) * m).astype(np.int64), 0, m - 1)
    x, y = q[:, 0].copy(), q[:, 1].copy()
    d = np.zeros(len(points), np.int64)
    s = m >> 1
    while s > 0:
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx) ^ ry)
        flip = ~ry & rx
        x[flip], y[flip] = m - 1 - x[flip], m - 1 - y[flip]
        sw = ~ry
        x[sw], y[sw] = y[sw], x[sw].copy()
        s >>= 1
    return np.argsort(d, kind="stable")


def _dots(points, dot_size, radius, gen) -> StrokeSet:
    """One straight quadratic per dot, ``DOT_LENGTH * dot_size`` long at a random angle,
    centred on the dot, each its own chain on layer 3."""
    n = len(points)
    ang = gen.uniform(0.0, math.pi, n)
    half = 0.5 * DOT_LENGTH * dot_size * np.stack([np.cos(ang), np.sin(ang)], 1)
    ctrl = np.stack([points - half, points, points + half], 1).astype(np.float32)
    return StrokeSet(ctrl, np.full((n, 2), radius, np.float32), group=np.arange(n),
                     layer=np.full(n, 3, np.int64))


def _path(points, radius) -> StrokeSet:
    """One chain of straight quadratics through ``points`` in order (P0 = the previous P2)."""
    p = points.astype(np.float32)
    a, b = p[:-1], p[1:]
    ctrl = np.stack([a, 0.5 * (a + b), b], 1)
    n = len(ctrl)
    return StrokeSet(ctrl, np.full((n, 2), radius, np.float32), group=np.zeros(n, np.int64),
                     layer=np.full(n, 3, np.int64))


def _path_length(points) -> float:
    if len(points) < 2:
        return 0.0
    d = np.diff(points, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def stipple(tone: np.ndarray, *, n_dots: int | None = None, spacing: float | None = None,
            dot_size: float = 1.0, iterations: int = 20, rng=0, pen: float | None = None,
            tsp: bool = False, max_dots: int = 100_000) -> StrokeSet:
    """Stipple a tone map: evenly spread dots, denser where darker, as plottable strokes.

    The dots are :func:`stipple_points` (weighted Voronoi stippling, Secord 2002). Each dot is
    one straight quadratic Bézier ``DOT_LENGTH * dot_size`` (half of ``dot_size``) long, P1 at
    its middle, at a random angle (no direction in the texture), centred on the dot; with its
    round caps its footprint is about ``dot_size`` across. Each dot is its own chain, the
    chains in Hilbert-curve order from the top-left corner (short pen-up moves; ``to_svg``'s
    pen order improves on it). With ``tsp=True`` the dots become ONE chain instead: straight
    strokes from dot to dot in :func:`tsp_order` (each stroke's P0 is the previous one's P2).

    Measured (2 slow, shared cores) on ``filters.tone_map(skimage.data.camera())`` (512 x 512):
    5 000 dots in 2.5 s (``tsp=True`` 3.2-4.4 s); the default 3 px spacing asks for 16 585
    dots and a supersampled grid, 12 s.

    Args:
        tone: float (H, W) ink in [0, 1] (1 = full ink), e.g. :func:`filters.tone_map`.
        n_dots: number of dots (integer >= 0), or by the dot-count law from ``spacing``.
        spacing: dot spacing (px, >= 0.5) at the darkest tone; default: from ``pen`` (so that
            the darkest tone gets :data:`PEN_STIPPLE_DARKEST` of ink coverage, with ``tsp``
            :data:`PEN_LINE_DARKEST`), else 3 px.
        dot_size: a dot's width (px, in (0, 100]): the radius is ``dot_size / 2`` (without pen).
        iterations: Lloyd steps, integer in [0, 200].
        rng: seed (integer) or ``numpy.random.Generator``: the initial dots and the dots' angles.
        pen: optional pen width in source px (:func:`vectorize.pen_px`): radius ``pen / 2``, and
            the default spacing follows it.
        tsp: one continuous line through all dots (the single-line variant).
        max_dots: more dots than this raises ``ValueError``.

    Returns:
        :class:`StrokeSet` on ``layer`` 3 with ``meta`` ``height``, ``width``, ``dots`` (how many),
        ``spacing`` (px at the darkest tone) and, with ``tsp``, ``path_length`` (px, the pen-down
        line) and ``nn_length`` (the nearest-neighbour tour's). A white tone gives no strokes.

    Example:
        >>> import numpy as np
        >>> s = stipple(np.full((40, 40), 0.5, np.float32), spacing=4.0)
        >>> bool(len(s) == s.meta["dots"] == s.n_chains > 0), int(s.layer[0])
        (True, 3)
    """
    tone = _check_tone(tone)
    dot_size = check_range(dot_size, "dot_size", 0.0, 100.0, lo_open=True)
    if pen is not None:
        pen = check_range(pen, "pen", 0.0, 100.0, lo_open=True)
    iterations = check_int(iterations, "iterations", 0, 200)
    if not isinstance(tsp, (bool, np.bool_)):
        raise ValueError(f"tsp must be True or False, got {tsp!r}")
    gen = np.random.default_rng(check_seed(rng, "rng"))
    n, s = _dot_count(tone, n_dots, spacing, pen, dot_size, max_dots, PEN_LINE_DARKEST if tsp else PEN_STIPPLE_DARKEST)
    pts = _stipple_points(tone, n, iterations, gen)
    h, w = tone.shape
    radius = (pen if pen is not None else dot_size) / 2.0
    meta = dict(height=h, width=w, dots=len(pts), spacing=s)
    if not len(pts):
        out = StrokeSet.empty()
    elif tsp and len(pts) > 1:
        order, info = _tsp(pts)
        out = _path(pts[order], radius)
        meta.update(path_length=info["path_length"], nn_length=info["nn_length"])
    else:
        pts = pts[_hilbert_order(pts, max(h, w))]
        out = _dots(pts, dot_size, radius, gen)
        if tsp:
            meta.update(path_length=0.0, nn_length=0.0)
    out.meta.update(meta)
    return out


# --------------------------------------------------------------------------------------------
# the single line
# --------------------------------------------------------------------------------------------

def _tsp(points, *, two_opt=True, or_opt=True, max_passes=50, neighbours=8, max_evals=30_000_000):
    """(order, {"nn_length", "path_length", "evaluations"}) of :func:`tsp_order`."""
    from ._order import _greedy, local_search

    n = len(points)
    if n < 2:
        return np.arange(n), {"nn_length": 0.0, "path_length": 0.0, "evaluations": 0}
    # a point is a chain whose start and end coincide; the tour starts nearest the origin
    order, rev = _greedy(points, points, np.zeros(2))
    nn = _path_length(points[order])
    evals = 0
    if two_opt:
        # start = the tour's first point: the first move costs 0 before the search, so the
        # open path after it is never longer than the nearest-neighbour tour
        order, rev, evals = local_search(order, rev, points, points, points[order[0]],
                                         k=2 * neighbours, max_len=3 if or_opt else 0,
                                         max_evals=max_evals, max_rounds=max_passes)
    order = np.asarray(order, np.int64)
    return order, {"nn_length": nn, "path_length": _path_length(points[order]), "evaluations": int(evals)}


def tsp_order(points, *, rng=0, two_opt: bool = True, or_opt: bool = True, max_passes: int = 50,
              neighbours: int = 8) -> np.ndarray:
    """A short open path through ``points``: the permutation to visit them in.

    A nearest-neighbour tour from the point nearest the origin (the plotter's home; ties: the
    lower index), then :func:`vectorize._order.local_search` on it: neighbour-limited 2-opt (the
    ``neighbours`` nearest points of a path end are the candidates; every pair below 1 000
    points) alternating with Or-opt (a run of 1-3 points moved, kept or reversed, next to one
    of its ends' nearest points), to a local optimum or ``max_passes`` rounds. Only improving
    moves are made, so the path is never longer than the nearest-neighbour tour. The search is
    deterministic: the same points give the same order, with or without numba (which compiles
    the kernels; without it they run as plain Python, slower).

    Measured on 5 000 uniform random points in 512 x 512 px (2 slow, shared cores): 0.7 s in
    all with numba loaded (the tour 0.5 s, the search 0.2 s; numba's first load in a process
    adds about 0.8 s), 8.5-9.5 s as plain Python (1.3 s with ``or_opt=False``); the path is
    16 % shorter than the nearest-neighbour tour (26 980 px against 31 936) and about 5 %
    above the expected optimal tour, 0.7124 sqrt(N A).

    Args:
        points: (N, 2) finite positions (px).
        rng: seed or Generator, accepted for the project's randomness contract; the present
            search draws no random numbers.
        two_opt: run the local search (False: the nearest-neighbour tour).
        or_opt: Or-opt moves beside 2-opt.
        max_passes: rounds of the local search (2-opt sweep then Or-opt), integer in [1, 10 000].
        neighbours: candidate neighbours per path end, integer in [2, 64].

    Returns:
        (N,) int64 permutation of ``range(N)``.

    Example:
        >>> import numpy as np
        >>> tsp_order(np.array([[0.0, 0.0], [3.0, 0.0], [1.0, 0.0], [2.0, 0.0]])).tolist()
        [0, 2, 3, 1]
    """
    p = _check_points(points)
    check_seed(rng, "rng")
    for v, name in ((two_opt, "two_opt"), (or_opt, "or_opt")):
        if not isinstance(v, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {v!r}")
    max_passes = check_int(max_passes, "max_passes", 1, 10_000)
    neighbours = check_int(neighbours, "neighbours", 2, 64)
    order, _ = _tsp(p, two_opt=bool(two_opt), or_opt=bool(or_opt), max_passes=max_passes,
                    neighbours=neighbours)
    return order


# --------------------------------------------------------------------------------------------
# measures
# --------------------------------------------------------------------------------------------

def _coverage(strokes: StrokeSet, h: int, w: int) -> np.ndarray:
    """Ink area (px², times opacity) of every stroke splatted bilinearly into an (H, W) array:
    a stroke of length L and radius r covers ``2 r L``, plus ``pi r^2`` for the round caps once
    per chain; spread over samples at most 0.5 px apart along the curve."""
    from .bezier import evaluate

    out = np.zeros(h * w, np.float64)
    if not len(strokes):
        return out.reshape(h, w)
    r = strokes.radius.mean(1).astype(np.float64)
    length = strokes.lengths(8).astype(np.float64)
    first = np.zeros(len(strokes), bool)
    first[[c[0] for c in strokes.chains()]] = True
    area = (2 * r * length + np.pi * r * r * first) * strokes.opacity.mean(1)
    m = np.clip(np.ceil(length / 0.5), 1, 10_000).astype(np.int64)
    sid = np.repeat(np.arange(len(strokes)), m)
    k = np.arange(len(sid)) - np.repeat(np.cumsum(m) - m, m)
    t = ((k + 0.5) / m[sid]).astype(np.float32)
    pts = evaluate(strokes.control[sid], t).astype(np.float64) - 0.5  # pixel centres at +0.5
    a = area[sid] / m[sid]
    x0, y0 = np.floor(pts[:, 0]), np.floor(pts[:, 1])
    fx, fy = pts[:, 0] - x0, pts[:, 1] - y0
    for dx, dy, wt in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)), (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        xi = np.clip(x0 + dx, 0, w - 1).astype(np.int64)
        yi = np.clip(y0 + dy, 0, h - 1).astype(np.int64)
        out += np.bincount(yi * w + xi, weights=a * wt, minlength=out.size)
    return out.reshape(h, w)


def stipple_tone_error(strokes: StrokeSet, tone: np.ndarray, *, blur: float | None = None) -> float:
    """How well the strokes' ink follows a tone: mean absolute difference of the two, blurred.

    The strokes' ink coverage (each stroke's ink area splatted at its position,
    :func:`_coverage`) and the tone are blurred by the same Gaussian (``blur`` px; default the
    dot spacing ``strokes.meta["spacing"]``, else ``sqrt(H W / number of strokes)``). The
    coverage is then scaled to the tone's total ink (a stippling's darkness is a style choice
    of dot size and spacing; the measure is whether the ink lies where the tone does), and the
    mean over the pixels of ``|scaled blurred coverage - blurred tone|`` is returned, in tone
    units (0 = the same distribution of ink). With no ink on one side it is not scaled.

    Args:
        strokes: a :class:`StrokeSet` in the tone's pixel frame (e.g. :func:`stipple`'s).
        tone: float (H, W) ink in [0, 1].
        blur: Gaussian sigma in px, (0, 64].

    Returns:
        The error, a float >= 0.
    """
    import cv2

    tone = _check_tone(tone)
    h, w = tone.shape
    if not isinstance(strokes, StrokeSet):
        raise ValueError(f"strokes must be a StrokeSet, got {type(strokes).__name__}")
    if blur is None:
        s = strokes.meta.get("spacing")
        blur = float(s) if s is not None and math.isfinite(s) else math.sqrt(h * w / max(1, len(strokes)))
        blur = min(64.0, max(1.0, blur))
    blur = check_sigma(blur, "blur")
    cov = _coverage(strokes, h, w)
    bc = cv2.GaussianBlur(cov, (0, 0), blur)
    bt = cv2.GaussianBlur(tone.astype(np.float64), (0, 0), blur)
    sc, st = float(bc.sum()), float(bt.sum())
    if sc > 0 and st > 0:
        bc *= st / sc
    return float(np.abs(bc - bt).mean())


def pen_up_travel(strokes: StrokeSet) -> float:
    """Total pen-up distance (px): from the end of each chain to the start of the next, in the
    stored chain order (:func:`vectorize.pen_travel` from the first chain's start, so the
    move from the plotter's home is not counted); 0 for fewer than two chains."""
    from ._order import chain_ends, pen_travel

    if not isinstance(strokes, StrokeSet):
        raise ValueError(f"strokes must be a StrokeSet, got {type(strokes).__name__}")
    chains, starts, _ = chain_ends(strokes)
    if len(chains) < 2:
        return 0.0
    return pen_travel(strokes, start=tuple(map(float, starts[0])))
