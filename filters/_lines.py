"""Soft boundary map -> drawn lines: thin, keep the strong, link the gaps, drop the crumbs.

What a person expects from an edge network's output drawn as ink: whole strokes, not dashes.
The steps (each a function of its own):

1. non-maximum suppression across the line: by default :func:`nms_ridge` (the structured
   edges NMS, its direction from the ridge's curvature, so a weak stretch of an outline keeps
   its pixels), or :func:`thin_edges` (Canny's, from the map's gradient; ``nms="gradient"``);
2. hysteresis between ``low`` and ``high`` (weak pixels survive where they touch strong ones),
   then one-pixel lines (``skimage.morphology.thin``) where the suppression left two;
3. :func:`link_gaps` — from each line end, look ahead along the line's own tangent (a cone of
   +-``cone`` degrees, up to ``gap`` px) for another line and bridge the gap with a straight
   segment;
4. :func:`drop_short` — connected pieces shorter than ``min_length`` px of centerline go;
5. drawn like a pen (:func:`pen_lines`, ``render="pen"``, the default since 2026-12-19): an
   anti-aliased stroke around the centerline whose radius follows the network's confidence
   (smoothed along the line) and tapers to a point over the last few pixels of each open end;
   ``render="disc"`` draws each centerline pixel as a disc of radius ``width * confidence``
   (the drawing before: aliased, one weight per half pixel).

Input: a soft map float32 (H, W) in [0, 1] (1 = certainly a boundary). Output: ink (H, W) in
[0, 1].
"""

from __future__ import annotations

import numpy as np

from sketchcore.checks import check_image, check_int, check_range

from ._edgemaps import nms_ridge, thin_edges

__all__ = ["link_gaps", "drop_short", "draw_lines", "pen_lines", "thin", "hysteresis"]


def _nabe(n: int) -> list:
    return [bool(n >> i & 1) for i in range(9)]


def _thin_luts() -> tuple[np.ndarray, np.ndarray]:
    """The two subiterations' deletion tables of Guo & Hall's thinning (1989), by the 8-bit code
    of a pixel's neighbours (weights 8 4 2 / 16 . 1 / 32 64 128): the tables of
    ``skimage.morphology.thin``, generated as its ``_generate_thin_luts`` does."""
    def g1(b):
        return sum(1 for i in (0, 2, 4, 6) if not b[i] and (b[i + 1] or b[(i + 2) % 8])) == 1

    def g2(b):
        n1 = sum(1 for k in (1, 3, 5, 7) if b[k] or b[k - 1])
        n2 = sum(1 for k in (1, 3, 5, 7) if b[k] or b[(k + 1) % 8])
        return min(n1, n2) in (2, 3)

    bits = [_nabe(n) for n in range(256)]
    g12 = np.array([g1(b) and g2(b) for b in bits])
    g3 = np.array([not ((b[1] or b[2] or not b[7]) and b[0]) for b in bits])
    g3p = np.array([not ((b[5] or b[6] or not b[3]) and b[4]) for b in bits])
    return g12 & g3, g12 & g3p


_LUTS: list = []
#: the neighbour weights of the thinning's 8-bit codes
_THIN_MASK = np.array([[8, 4, 2], [16, 0, 1], [32, 64, 128]], np.float32)


def thin(image: np.ndarray, max_num_iter: int | None = None) -> np.ndarray:
    """One-pixel lines of a binary image: ``skimage.morphology.thin`` (Guo & Hall), the same
    pixels, with the neighbour codes from ``cv2.filter2D`` on the bounding box of what is left
    (7x faster on a 1 MP line map). ``image`` bool (H, W); returns bool (H, W).

    Example:
        >>> import numpy as np
        >>> from skimage.morphology import thin as sk_thin
        >>> a = np.zeros((9, 9), bool); a[2:7, 1:8] = True
        >>> bool((thin(a) == sk_thin(a)).all())
        True
    """
    import cv2

    if not _LUTS:
        _LUTS.extend(_thin_luts())
    a = np.asarray(image, bool)
    if a.ndim != 2:
        raise ValueError(f"thin needs a 2-D image, got shape {a.shape}")
    out = np.zeros(a.shape, bool)
    ys, xs = np.nonzero(a)
    if not len(ys):
        return out
    y0, y1, x0, x1 = max(0, ys.min() - 1), ys.max() + 2, max(0, xs.min() - 1), xs.max() + 2
    skel = a[y0:y1, x0:x1].astype(np.uint8)
    limit = np.inf if not max_num_iter else max_num_iter
    n_old, n_new, it = -1, int(skel.sum()), 0
    while n_old != n_new and it < limit:
        n_old = n_new
        for lut in _LUTS:
            code = cv2.filter2D(skel, -1, _THIN_MASK, borderType=cv2.BORDER_CONSTANT)
            skel[lut[code]] = 0
        n_new = int(skel.sum())
        it += 1
    out[y0:y1, x0:x1] = skel.astype(bool)
    return out

def _endpoints(skel: np.ndarray) -> np.ndarray:
    import cv2

    n = cv2.filter2D(skel.astype(np.uint8), -1, np.ones((3, 3), np.float32), borderType=cv2.BORDER_CONSTANT)
    return np.argwhere(skel & (n == 2))  # itself + one neighbour


#: the 8 neighbours in the order the tangent walk tries them (row by row)
_NEIGHBOURS = np.array([(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx])


def _tangents(skel: np.ndarray, ends: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(unit directions (N, 2) pointing *out* of the line at each end, bool (N,) where one
    exists): from each end, up to ``steps`` pixels walked along the line (each step the first
    unvisited line neighbour, row by row), the direction from the walk's last pixel to the end;
    none where the walk has fewer than 3 pixels. All ends walk at once."""
    h, w = skel.shape
    n = len(ends)
    path = np.empty((n, steps + 1, 2), np.int64)
    path[:, 0] = ends
    length = np.ones(n, np.int64)
    cur = ends.astype(np.int64).copy()
    active = np.ones(n, bool)
    for k in range(steps):
        if not active.any():
            break
        cand = cur[:, None, :] + _NEIGHBOURS[None]  # (N, 8, 2)
        inside = (cand[..., 0] >= 0) & (cand[..., 0] < h) & (cand[..., 1] >= 0) & (cand[..., 1] < w)
        cy, cx = np.clip(cand[..., 0], 0, h - 1), np.clip(cand[..., 1], 0, w - 1)
        ok = inside & skel[cy, cx]
        seen = (cand[:, :, None, :] == path[:, None, : k + 1, :]).all(-1).any(-1)  # (N, 8)
        ok &= ~seen & active[:, None]
        found = ok.any(1)
        first = np.argmax(ok, 1)
        nxt = cand[np.arange(n), first]
        path[found, k + 1] = nxt[found]
        cur[found] = nxt[found]
        length[found] += 1
        active &= found
    last = path[np.arange(n), length - 1]
    d = (path[:, 0] - last).astype(float)
    norm = np.hypot(d[:, 0], d[:, 1])
    valid = (length >= 3) & (norm > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = d / norm[:, None]
    return t, valid


def link_gaps(lines: np.ndarray, *, gap: float = 6.0, cone: float = 30.0, steps: int = 6) -> np.ndarray:
    """Bridge gaps between line pieces: from each end of a one-pixel line, the nearest pixel
    of *another* piece within ``gap`` px and ``cone`` degrees of the end's tangent is joined
    to it by a straight segment (ties: the first in row order). ``lines`` bool (H, W) (thin);
    returns bool (H, W). Every end is searched at once (numpy), against the pieces as they were
    before any bridge, so the order of the ends does not matter."""
    import cv2

    gap = check_range(gap, "gap", 0, 64)
    cone = check_range(cone, "cone", 0, 90)
    steps = check_int(steps, "steps", 2, 64)
    skel = np.asarray(lines, bool).copy()
    if gap == 0 or not skel.any():
        return skel
    lab = _label(skel, 8)
    out = skel.astype(np.uint8)
    ends = _endpoints(skel)
    if not len(ends):
        return skel
    t, valid = _tangents(skel, ends, steps)
    ends, t = ends[valid], t[valid]
    r = int(np.ceil(gap))
    yy, xx = np.mgrid[-r:r + 1, -r:r + 1]
    dist = np.hypot(yy, xx).ravel()
    keep = (dist > 0) & (dist <= gap)
    # candidate offsets nearest first, ties in row order (what an argmin over the window picks)
    order = np.lexsort((xx.ravel()[keep], yy.ravel()[keep], dist[keep]))
    off = np.stack([yy.ravel()[keep][order], xx.ravel()[keep][order]], 1)
    d = dist[keep][order]
    cos_min = np.cos(np.deg2rad(cone))
    h, w = skel.shape
    chunk = max(1, 2_000_000 // max(1, len(off)))
    for i in range(0, len(ends), chunk):
        e, te = ends[i:i + chunk], t[i:i + chunk]
        q = e[:, None, :] + off[None]  # (n, M, 2)
        inside = (q[..., 0] >= 0) & (q[..., 0] < h) & (q[..., 1] >= 0) & (q[..., 1] < w)
        lq = lab[np.clip(q[..., 0], 0, h - 1), np.clip(q[..., 1], 0, w - 1)]
        cos = (off[None, :, 0] * te[:, None, 0] + off[None, :, 1] * te[:, None, 1]) / d[None]
        ok = inside & (lq > 0) & (lq != lab[e[:, 0], e[:, 1]][:, None]) & (cos >= cos_min)
        hit = ok.any(1)
        first = np.argmax(ok, 1)
        for (y, x), (ty, tx) in zip(e[hit], q[hit, first[hit]]):
            cv2.line(out, (int(x), int(y)), (int(tx), int(ty)), 1, 1)
    return out.astype(bool)


def drop_short(lines: np.ndarray, *, min_length: float = 8.0) -> np.ndarray:
    """Remove 8-connected pieces with fewer than ``min_length`` pixels (a one-pixel line's
    pixel count is about its length in px). ``lines`` bool (H, W); returns bool (H, W)."""
    min_length = check_range(min_length, "min_length", 0, 1e6)
    a = np.asarray(lines, bool)
    if min_length <= 1 or not a.any():
        return a.copy()
    lab = _label(a, 8)
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    return (sizes >= min_length)[lab]


def _label(mask: np.ndarray, connectivity: int) -> np.ndarray:
    """Connected pieces of a bool mask, int32 labels (0: background), 4- or 8-connected:
    OpenCV's labelling (the pieces of ``skimage.measure.label`` / ``scipy.ndimage.label``,
    numbered in another order), without importing either."""
    import cv2

    return cv2.connectedComponents(np.asarray(mask, np.uint8), connectivity=connectivity, ltype=cv2.CV_32S)[1]


def hysteresis(image: np.ndarray, low: float, high: float) -> np.ndarray:
    """Hysteresis thresholding: the pixels above ``low`` whose 4-connected piece above ``low``
    holds a pixel above ``high`` (``skimage.filters.apply_hysteresis_threshold``'s pixels, with
    OpenCV's labelling). ``image`` float (H, W); returns bool (H, W).

    Example:
        >>> import numpy as np
        >>> m = np.array([[0.9, 0.4, 0.4, 0.0, 0.4]])
        >>> hysteresis(m, 0.3, 0.6).tolist()
        [[True, True, True, False, False]]
    """
    a = np.asarray(image)
    low = min(float(low), float(high))
    lab = _label(a > low, 4)
    strong = np.zeros(int(lab.max()) + 1, bool)
    strong[lab[a > high]] = True
    strong[0] = False
    return strong[lab]


def _distance_to_end(skel: np.ndarray, limit: float = np.inf) -> np.ndarray:
    """Geodesic distance (px, along the 8-connected centerline: 1 a side step, sqrt 2 a
    diagonal one) of every centerline pixel to the nearest open end of its piece; inf on closed
    loops and off the line. Exact below ``limit``; at or above it, some value >= ``limit`` (the
    taper reads nothing beyond): Bellman-Ford over the line's pixels only, one round per pixel
    of ``limit``, since a path shorter than ``limit`` has fewer steps than that."""
    h, w = skel.shape
    out = np.full(skel.shape, np.inf)
    ends = _endpoints(skel)
    if not len(ends):
        return out
    ys, xs = np.nonzero(skel)
    index = np.full((h + 2, w + 2), -1, np.int64)  # the line pixels' numbers, -1 off the line
    index[ys + 1, xs + 1] = np.arange(len(ys))
    d = np.full(len(ys) + 1, np.inf)  # the last entry: off the line, forever inf
    d[index[ends[:, 0] + 1, ends[:, 1] + 1]] = 0.0
    nbrs = [(index[ys + 1 + dy, xs + 1 + dx], float(np.hypot(dy, dx))) for dy, dx in _NEIGHBOURS]
    rounds = len(ys) if not np.isfinite(limit) else int(np.ceil(limit)) + 1
    for _ in range(max(1, rounds)):
        new = d[:-1].copy()
        for nb, step in nbrs:
            np.minimum(new, d[nb] + step, out=new)  # nb = -1 reads the inf entry
        if np.array_equal(new, d[:-1]):
            break
        d[:-1] = new
    out[ys, xs] = d[:-1]
    return out


def pen_lines(centerline: np.ndarray, confidence: np.ndarray, *, width: float = 1.0,
              min_width: float = 0.35, taper: float = 6.0, smooth: float = 2.0) -> np.ndarray:
    """Ink of pen strokes drawn along a one-pixel centerline: anti-aliased, weighted, tapered.

    Each centerline pixel p gets a radius ``r_p = width * (min_width + (1 - min_width) * c_p) *
    t_p``: ``c_p`` the confidence averaged along the line (a Gaussian of ``smooth`` px over the
    line's own pixels), ``t_p = sqrt(min(1, (d_p + 0.5) / taper))`` with ``d_p`` the distance
    along the line to its nearest open end (closed loops do not taper). The ink at pixel x is
    the coverage of the union of the discs, ``max_p clip(r_p + 0.5 - |x - p|, 0, 1)`` (a box
    filter of one pixel: grey values across the edge of the stroke), evaluated with one
    Euclidean distance transform per quarter pixel of radius.

    Args:
        centerline: bool (H, W), one-pixel lines (e.g. after NMS, hysteresis and thinning).
        confidence: float32 (H, W) in [0, 1], read on the centerline.
        width: radius in px at full confidence, in (0, 8].
        min_width: the radius at zero confidence, as a fraction of ``width``, in [0, 1].
        taper: the length in px over which an open end narrows to a point (0: no taper).
        smooth: the length in px over which the confidence is averaged along the line.

    Returns:
        ink float32 (H, W) in [0, 1].

    Example:
        >>> import numpy as np
        >>> c = np.zeros((20, 40), bool); c[10, 5:35] = True
        >>> ink = pen_lines(c, np.full((20, 40), 0.8, np.float32), width=1.5)
        >>> bool(ink[10, 20] == 1), bool(0 < ink[11, 20] < 1), bool(ink[10, 5] < ink[10, 20])
        (True, True, True)
    """
    import cv2

    skel = np.asarray(centerline, bool)
    conf = check_image(confidence, name="confidence", channels=(1,))
    if conf.shape != skel.shape:
        raise ValueError(f"confidence must have the centerline's shape {skel.shape}, got {conf.shape}")
    width = check_range(width, "width", 0, 8, lo_open=True)
    min_width = check_range(min_width, "min_width", 0, 1)
    taper = check_range(taper, "taper", 0, 1e4)
    smooth = check_range(smooth, "smooth", 0, 100)
    if not skel.any():
        return np.zeros(skel.shape, np.float32)
    m = skel.astype(np.float32)
    c = np.clip(conf, 0, 1) * m
    if smooth > 0:  # the mean confidence of the line's own pixels nearby
        c = cv2.GaussianBlur(c, (0, 0), smooth) / np.maximum(cv2.GaussianBlur(m, (0, 0), smooth), 1e-6)
    r = width * (min_width + (1 - min_width) * np.clip(c, 0, 1))
    if taper > 0:
        r = r * np.sqrt(np.minimum(1.0, (_distance_to_end(skel, taper) + 0.5) / taper))
    r = np.where(skel, np.maximum(r, 0.25), 0.0)
    return _disc_coverage(skel, r)


def _disc_coverage(skel: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``max_p clip(L_p + 0.5 - |x - p|, 0, 1)`` over the centreline pixels p, ``L_p`` their
    radius ``r`` floored to a quarter pixel: the coverage of discs of radius >= each level is
    ``clip(level + 0.5 - d, 0, 1)`` with ``d`` the Euclidean distance to the nearest centre of
    that level or more. Scattered from the centres over the offsets their discs reach (a thin
    line covers few pixels), or, for wide pens whose discs reach many offsets, one distance
    transform per level: the same values either way (float32 distances sqrt(dy^2 + dx^2))."""
    import cv2

    levels = np.arange(0.25, float(r.max()) + 0.25, 0.25)
    ys, xs = np.nonzero(skel)
    rv = r[ys, xs]
    lvl = np.zeros(len(rv))  # each centre's quarter-pixel level
    for lv in levels:
        sel = rv >= lv - 1e-6
        if not sel.any():
            break
        lvl[sel] = lv
    top = float(lvl.max())
    reach = int(np.floor(top + 0.5))
    offs = [(dy, dx, d) for dy in range(-reach, reach + 1) for dx in range(-reach, reach + 1)
            if (d := np.sqrt(np.float32(dy * dy + dx * dx))) < top + 0.5]
    ink = np.zeros(skel.shape, np.float32)
    if len(offs) > 4 * len(levels) + 8:  # wide discs: a distance transform per level is cheaper
        for lv in levels:
            src = r >= lv - 1e-6
            if not src.any():
                break
            d = cv2.distanceTransform((~src).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
            np.subtract(np.float32(lv + 0.5), d, out=d)  # in place: the same numbers, no temporaries
            np.clip(d, 0, 1, out=d)
            np.maximum(ink, d, out=ink)
        return ink
    h, w = skel.shape
    flat = ink.ravel()
    top_ink = (lvl + 0.5).astype(np.float32)
    for dy, dx, d in offs:
        v = top_ink - d
        ty, tx = ys + dy, xs + dx
        keep = (v > 0) & (ty >= 0) & (ty < h) & (tx >= 0) & (tx < w)
        np.maximum.at(flat, ty[keep] * w + tx[keep], np.minimum(v[keep], np.float32(1)))
    return ink


def draw_lines(strength: np.ndarray, *, low: float = 0.3, high: float = 0.6, gap: float = 6.0,
               min_length: float = 10.0, width: float = 1.5, sigma: float = 1.0,
               nms: str = "ridge", render: str = "pen", taper: float = 6.0) -> np.ndarray:
    """A soft boundary map drawn as whole pen strokes (see the module docstring).

    Args:
        strength: float32 (H, W) in [0, 1], e.g. :func:`gan.predict_edges`'s map.
        low, high: hysteresis thresholds on the thinned map, 0 <= low < high <= 1.
        gap: bridge gaps up to this many px along a line's tangent (0: no linking).
        min_length: drop pieces shorter than this (px; 0 keeps all).
        width: stroke radius in px at full confidence, in [0, 8] (0: one-pixel lines).
        sigma: the blur (px) behind the thinning direction of ``nms="gradient"``.
        nms: ``"ridge"`` (:func:`nms_ridge`, the default since 2026-12: the default
            `learned` drawing of a dark disc came out open with :func:`thin_edges`, whose
            direction turns along the line where the ridge dips) or ``"gradient"``
            (:func:`thin_edges`, the drawing before).
        render: ``"pen"`` (:func:`pen_lines`: anti-aliased, weighted by confidence, tapered
            ends) or ``"disc"`` (discs of radius ``width * confidence`` on the centerline).
        taper: for ``render="pen"``, the length in px over which an open end narrows.

    Returns:
        ink float32 (H, W) in [0, 1].

    Example:
        >>> import numpy as np
        >>> m = np.zeros((32, 32), np.float32); m[8:24, 16] = 0.9
        >>> ink = draw_lines(m, min_length=4)
        >>> bool(ink[16, 16] > 0.5), bool(ink[16, 4] == 0)
        (True, True)
    """
    import cv2

    s = check_image(strength, name="strength", channels=(1,))
    low = check_range(low, "low", 0, 1)
    high = check_range(high, "high", 0, 1)
    if not low < high:
        raise ValueError(f"need low < high, got low={low!r}, high={high!r}")
    width = check_range(width, "width", 0, 8)
    if render not in ("pen", "disc"):
        raise ValueError(f"render must be 'pen' or 'disc', got {render!r}")
    if nms == "ridge":
        keep = thin(hysteresis(nms_ridge(s, floor=low), low, high))  # below low: never kept
    elif nms == "gradient":
        keep = hysteresis(thin_edges(s, sigma=sigma), low, high)
    else:
        raise ValueError(f"nms must be 'ridge' or 'gradient', got {nms!r}")
    keep = link_gaps(keep, gap=gap)
    keep = drop_short(keep, min_length=min_length)
    conf = np.where(keep, np.maximum(s, low), 0).astype(np.float32)
    if width <= 0:
        return keep.astype(np.float32)
    if render == "pen":
        return pen_lines(keep, conf, width=width, taper=taper)
    ink = keep.astype(np.float32)
    # line weight from confidence: discs of radius width * confidence, in half-pixel levels
    for r in np.arange(0.5, width + 1e-6, 0.5):
        sel = (conf * width >= r).astype(np.uint8)
        if not sel.any():
            break
        k = int(np.ceil(r))
        disc = (np.hypot(*np.mgrid[-k:k + 1, -k:k + 1]) <= r + 0.25).astype(np.uint8)
        ink = np.maximum(ink, cv2.dilate(sel, disc).astype(np.float32))
    return np.clip(cv2.GaussianBlur(ink, (0, 0), 0.5) * 1.5, 0.0, 1.0).astype(np.float32)
