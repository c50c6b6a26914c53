"""Tone as hatching: families of parallel open strokes whose spacing follows the darkness."""

from __future__ import annotations

import math

import numpy as np

from ._strokes import StrokeSet

__all__ = ["hatch", "HATCH_ANGLES", "line_thresholds", "pen_px", "pen_spacing"]

#: default directions of the hatching families (degrees, counter-clockwise from +x on screen,
#: i.e. y up): the first family, cross-hatching at darker tones, then the diagonals' cross
HATCH_ANGLES = (45.0, -45.0, 0.0, 90.0)

_BITREV = {1: [0], 2: [0, 1], 4: [0, 2, 1, 3], 8: [0, 4, 2, 6, 1, 5, 3, 7]}


def line_thresholds(n_families: int, *, sublevels: int = 4, min_tone: float = 0.05) -> np.ndarray:
    """Tone above which each line of each family is drawn: (n_families, sublevels).

    Family ``f`` covers the tone band ``[min_tone + f b, min_tone + (f + 1) b)`` with
    ``b = (1 - min_tone) / n_families``; inside it, line ``i`` of the family (``i mod
    sublevels`` in bit-reversed order) starts at ``min_tone + f b + b r / sublevels``. So a
    light tone gets every ``sublevels``-th line, darker tones halve the spacing, and darker
    still add the next family (cross-hatching).
    """
    b = (1.0 - min_tone) / n_families
    r = np.arange(sublevels)
    return np.array([[min_tone + f * b + b * rr / sublevels for rr in r] for f in range(n_families)])


#: ink coverage that the darkest tone gets from all families with a pen (:func:`pen_spacing`)
PEN_DARKEST = 0.9


def pen_px(width: int, height: int, *, paper: str | None = "a4", paper_size_mm=None,
           margin_mm: float = 10.0, pen_width_mm: float = 0.3) -> float:
    """The pen's width in source pixels when a ``width`` x ``height`` drawing is fitted on the
    paper as :func:`vectorize.to_svg` fits it (inside the margins, portrait or landscape)."""
    from ._svg_write import PAPER_SIZES_MM

    if not (pen_width_mm > 0 and math.isfinite(pen_width_mm)):
        raise ValueError(f"pen_width_mm must be a finite number > 0, got {pen_width_mm!r}")
    if paper_size_mm is not None:
        pw, ph = map(float, paper_size_mm)
    else:
        key = str(paper).lower()
        if key not in PAPER_SIZES_MM:
            raise ValueError(f"paper must be one of {', '.join(map(repr, PAPER_SIZES_MM))}, got {paper!r}")
        pw, ph = PAPER_SIZES_MM[key]
        if (width > height) != (pw > ph):
            pw, ph = ph, pw
    mm_per_px = min((pw - 2 * margin_mm) / width, (ph - 2 * margin_mm) / height)
    return float(pen_width_mm) / mm_per_px


def pen_spacing(pen: float, n_families: int = len(HATCH_ANGLES), darkest: float = PEN_DARKEST) -> float:
    """Densest line spacing (px) for a pen ``pen`` px wide: all ``n_families`` families at that
    spacing cover ``darkest`` of the paper (crossing families overlap at random:
    ``1 - (1 - pen / spacing) ** n_families = darkest``); at least 0.5 px."""
    return max(0.5, pen / (1.0 - (1.0 - darkest) ** (1.0 / n_families)))


def _pen_tone(tone, n_families, min_tone, ratio):
    """Remap the tone so that the expected pen coverage equals it: family f draws the fraction
    clip((t - min_tone - f b) / b, 0, 1) of its lines (b the band), each covering ``ratio`` =
    pen / spacing, crossing families overlapping at random; inverted by a lookup table."""
    b = (1.0 - min_tone) / n_families
    g = np.linspace(min_tone, 1.0, 1025)
    frac = np.clip((g[None] - min_tone - b * np.arange(n_families)[:, None]) / b, 0, 1)
    cov = 1.0 - np.prod(1.0 - min(ratio, 1.0) * frac, axis=0)
    out = np.interp(tone, cov, g).astype(np.float32)  # cov rises strictly from 0
    return np.where(tone > min_tone, out, tone).astype(np.float32)


def _check(tone, spacing, angles, sublevels, min_tone, min_length, width):
    a = np.asarray(tone)
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.floating) or not np.all(np.isfinite(a)):
        raise ValueError(f"tone must be a finite float array (H, W) in [0, 1], got {a.dtype} {a.shape}")
    for v, name in ((spacing, "spacing"), (width, "width")):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0 (px), got {v!r}")
    if spacing < 0.5:
        raise ValueError(f"spacing must be >= 0.5 px, got {spacing!r}")
    if sublevels not in _BITREV:
        raise ValueError(f"sublevels must be 1, 2, 4 or 8, got {sublevels!r}")
    if not 0 <= min_tone < 1:
        raise ValueError(f"min_tone must be in [0, 1), got {min_tone!r}")
    if not min_length >= 0:
        raise ValueError(f"min_length must be >= 0 px, got {min_length!r}")
    angles = [float(x) for x in np.atleast_1d(np.asarray(angles, float))]
    if not angles or not all(math.isfinite(x) for x in angles):
        raise ValueError(f"angles must be one or more finite numbers (degrees), got {angles!r}")
    return np.clip(a.astype(np.float32), 0, 1), angles


def _family(tone, thr, theta_deg, spacing, sublevels, min_length, box, region=None):
    """Runs of one family inside ``box`` (x0, y0, x1, y1): list of (p0, p1) arrays."""
    h, w = tone.shape
    th = math.radians(theta_deg)
    d = np.array([math.cos(th), -math.sin(th)])  # y down on screen: the angle is counter-clockwise
    n = np.array([-d[1], d[0]])
    x0, y0, x1, y1 = box
    corners = np.array([[x0, y0], [x1, y0], [x0, y1], [x1, y1]], float)
    u, v = corners @ d, corners @ n
    # lines on a grid anchored at the origin, so neighbouring regions line up
    i0, i1 = math.floor(v.min() / spacing), math.ceil(v.max() / spacing)
    idx = np.arange(i0, i1 + 1)
    if not len(idx):
        return np.zeros((0, 2, 2)), np.zeros(0, int)
    step = 0.5
    us = np.arange(math.floor(u.min()), math.ceil(u.max()) + step, step)
    vs = (idx + 0.5) * spacing
    px = us[None, :] * d[0] + vs[:, None] * n[0]
    py = us[None, :] * d[1] + vs[:, None] * n[1]
    ok = (px >= x0) & (px < x1) & (py >= y0) & (py < y1)
    xi = np.clip(px.astype(np.int64), 0, w - 1)
    yi = np.clip(py.astype(np.int64), 0, h - 1)
    order = np.asarray(_BITREV[sublevels])
    t_line = thr[order[np.mod(idx, sublevels)]]
    on = ok & (tone[yi, xi] > t_line[:, None])
    if region is not None:
        on &= region[yi, xi]
    pad = np.zeros((len(idx), 1), bool)
    e = np.diff(np.concatenate([pad, on, pad], axis=1).astype(np.int8), axis=1)
    li, s = np.nonzero(e == 1)
    _, t = np.nonzero(e == -1)  # same row order: runs alternate start/end along each row
    keep = (t - 1 - s) * step >= min_length
    li, s, t = li[keep], s[keep], t[keep] - 1
    p0 = np.stack([px[li, s], py[li, s]], 1)
    p1 = np.stack([px[li, t], py[li, t]], 1)
    # boustrophedon: every other line runs backwards (the pen order then starts well)
    back = np.mod(idx[li], 2) == 1
    p0[back], p1[back] = p1[back].copy(), p0[back].copy()
    return np.stack([p0, p1], 1), idx[li]


def hatch(tone: np.ndarray, *, spacing: float = 2.0, angles=HATCH_ANGLES, sublevels: int = 4,
          min_tone: float = 0.05, min_length: float = 3.0, width: float = 1.0, flow=None,
          flow_cell: int = 24, pen: float | None = None, region=None) -> StrokeSet:
    """Hatch a tone map: families of parallel straight strokes, denser and crossed where darker.

    Family ``f`` (direction ``angles[f]``) has lines every ``spacing`` px; each line is drawn
    (clipped to where the tone exceeds its threshold, :func:`line_thresholds`) so that light
    tones get a line every ``sublevels * spacing`` px, darker tones every ``spacing`` px, and
    darker still the next family crosses it. Each run becomes one quadratic Bézier with its
    control point at the middle (a straight segment), in its own chain, ``layer`` 3.

    Args:
        tone: float (H, W) ink in [0, 1] (1 = full ink), e.g. :func:`filters.tone_map`.
        spacing: the densest line spacing of one family, px (>= 0.5); a plotter wants about two
            pen widths.
        angles: family directions in degrees (counter-clockwise from +x, as on screen).
        sublevels: 1, 2, 4 or 8 spacing steps inside one family.
        min_tone: tone below which nothing is drawn, [0, 1).
        min_length: runs shorter than this (px) are dropped.
        width: stroke width (px) stored as the radius (``width / 2``), for ``width_mode="variable"``.
        flow: optional (H, W, 2) unit tangents (:func:`filters.edge_tangent_flow`): each cell
            of ``flow_cell`` x ``flow_cell`` px is hatched with the first family along the
            cell's mean tangent direction and the others at the same offsets as ``angles``
            (straight strokes clipped to the cell: the hatching turns with the flow cell by cell).

        region: optional (H, W) bool mask: strokes only inside it, every run cut where it
            leaves the mask (e.g. the drawing's outlines taken out, so that no hatching line
            crosses an outline).
        pen: optional pen width in source px (:func:`pen_px` for a paper and a pen in mm): the
            spacing becomes :func:`pen_spacing` (``spacing`` is ignored) and the tone is remapped
            so that on paper the pen's mean coverage matches it (the darkest tone covers
            :data:`PEN_DARKEST`); ``width`` stays as given.

    Returns:
        :class:`StrokeSet` of straight quadratics (``layer`` = 3); empty where the tone is below
        ``min_tone`` everywhere (a white photo gives no hatching).

    Example:
        >>> import numpy as np
        >>> s = hatch(np.full((40, 40), 0.2, np.float32), spacing=2.0, angles=(0.0,))
        >>> bool(len(s) > 0), int(s.layer[0])
        (True, 3)
    """
    if pen is not None:
        if not (isinstance(pen, (int, float, np.floating)) and math.isfinite(pen) and pen > 0):
            raise ValueError(f"pen must be a finite number > 0 (px), got {pen!r}")
        spacing = pen_spacing(float(pen), len(np.atleast_1d(angles)))
    tone, angles = _check(tone, spacing, angles, sublevels, min_tone, min_length, width)
    if pen is not None:
        tone = _pen_tone(tone, len(angles), min_tone, float(pen) / spacing)
    h, w = tone.shape
    if region is not None:
        region = np.asarray(region)
        if region.shape != (h, w) or region.dtype != bool:
            raise ValueError(f"region must be a bool array of shape ({h}, {w}), got {region.dtype} {region.shape}")
    thr = line_thresholds(len(angles), sublevels=sublevels, min_tone=min_tone)
    segs = []
    if flow is None:
        for f, ang in enumerate(angles):
            sg, _ = _family(tone, thr[f], ang, spacing, sublevels, min_length, (0, 0, w, h), region)
            segs.append(sg)
    else:
        flow = np.asarray(flow, np.float32)
        if flow.shape != (h, w, 2):
            raise ValueError(f"flow must have shape ({h}, {w}, 2), got {flow.shape}")
        # doubled-angle mean of the tangents per cell: a direction, not a sign
        c2 = flow[..., 0] ** 2 - flow[..., 1] ** 2
        s2 = 2 * flow[..., 0] * flow[..., 1]
        cell = int(flow_cell)
        for y in range(0, h, cell):
            for x in range(0, w, cell):
                tt = tone[y:y + cell, x:x + cell]
                if not (tt > min_tone).any():
                    continue
                cs, ss = float(c2[y:y + cell, x:x + cell].sum()), float(s2[y:y + cell, x:x + cell].sum())
                a = 0.5 * math.degrees(math.atan2(ss, cs)) if abs(cs) + abs(ss) > 1e-6 else -angles[0]
                base = -a  # image y is down; hatch angles are counter-clockwise as on screen
                for f, ang in enumerate(angles):
                    sg, _ = _family(tone, thr[f], base + ang - angles[0], spacing, sublevels, min_length,
                                    (x, y, min(w, x + cell), min(h, y + cell)), region)
                    segs.append(sg)
    segs = [s for s in segs if len(s)]
    if not segs:
        s = StrokeSet.empty()
        s.meta.update(height=h, width=w)
        return s
    seg = np.concatenate(segs)
    ctrl = np.stack([seg[:, 0], 0.5 * (seg[:, 0] + seg[:, 1]), seg[:, 1]], 1).astype(np.float32)
    n = len(ctrl)
    out = StrokeSet(ctrl, np.full((n, 2), width / 2, np.float32), group=np.arange(n),
                    layer=np.full(n, 3, np.int64))
    out.meta.update(height=h, width=w)
    return out
