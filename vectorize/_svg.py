"""Plotter-ready SVG: one <path> per chain (M ... Q ...), byte-stable, with pen-travel ordering; a strict reader."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from xml.sax.saxutils import escape as xml_escape

import numpy as np

from ._strokes import StrokeSet

__all__ = ["to_svg", "write_svg", "read_svg", "SVGReadError", "order_chains", "pen_travel", "PAPER_SIZES_MM",
           "LAYER_NAMES", "LAYER_COLORS", "DEFAULT_PEN_WIDTH_MM", "WIDTH_MODES", "assign_layers", "parse_layers"]

PAPER_SIZES_MM = {"a3": (297.0, 420.0), "a4": (210.0, 297.0), "a5": (148.0, 210.0),
                  "a6": (105.0, 148.0), "letter": (215.9, 279.4), "legal": (215.9, 355.6)}


def chain_ends(s: StrokeSet):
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
    return float(_dist(down, prev).sum())


def order_chains(strokes: StrokeSet, *, start=(0.0, 0.0), two_opt: bool = True, or_opt: bool = True,
                 max_evals: int = 30_000_000) -> tuple[StrokeSet, dict]:
    """Reorder (and reverse) chains to shorten pen-up travel from ``start`` (where a plotter's
    pen waits): greedy nearest end, then a local search over the whole drawing to a local
    optimum (:mod:`vectorize._order`): 2-opt with path reversal (every run scored up to 1 000
    chains, neighbour lists of the 40 nearest chain ends above) alternating with Or-opt (a run
    of 1-8 chains moved, reversed or not, next to one of its ends' 40 nearest chain ends).

    ``two_opt=False`` keeps the greedy order; ``or_opt=False`` runs 2-opt alone. ``max_evals``
    bounds the candidate moves scored (a count of work, not a clock: the same strokes give the
    same order on any machine, with or without numba, so the SVG stays byte-stable).

    Returns:
        (reordered strokes, {"travel_before": px, "travel_after": px, "evaluations": n}).
    """
    from ._order import local_search

    chains, starts, ends = chain_ends(strokes)
    before = pen_travel(strokes, start=start)
    if len(chains) < 2:
        return strokes, {"travel_before": before, "travel_after": before, "evaluations": 0}
    order, rev = _greedy(starts, ends, np.asarray(start, np.float64))
    evals = 0
    if two_opt:
        order, rev, evals = local_search(order, rev, starts, ends, start, max_evals=int(max_evals),
                                         max_len=8 if or_opt else 0)
    # one permutation of the strokes: chains in the new order, reversed chains backwards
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
    out = StrokeSet(ctrl, rad, opa, strokes.color[perm], np.concatenate(grp), dict(strokes.meta),
                    strokes.layer[perm])
    return out, {"travel_before": before, "travel_after": pen_travel(out, start=start), "evaluations": evals}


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


def _dist(a, b):
    d = np.asarray(a) - np.asarray(b)
    return np.hypot(d[..., 0], d[..., 1])


def _fmt(v: float, precision: int) -> str:
    s = f"{v:.{precision}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _hex(rgb) -> str:
    r, g, b = (int(round(float(np.clip(c, 0, 1)) * 255)) for c in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def _positive(v, name):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(v)) or not float(v) > 0:
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")


def _check_writable(strokes, stroke_width, paper_size_mm) -> None:
    """Refuse what would write non-finite or non-positive numbers, before anything is written."""
    if not isinstance(strokes, StrokeSet):
        raise TypeError(f"strokes must be a StrokeSet, got {type(strokes).__name__}")
    if stroke_width is not None:
        _positive(stroke_width, "stroke_width")
    if paper_size_mm is not None:
        try:
            pw, ph = paper_size_mm
        except (TypeError, ValueError):
            raise ValueError(f"paper_size_mm must be (width, height) in mm, got {paper_size_mm!r}") from None
        _positive(pw, "paper_size_mm[0]")
        _positive(ph, "paper_size_mm[1]")
    for k in ("control", "radius", "opacity", "color"):
        a = np.asarray(getattr(strokes, k))
        if not np.all(np.isfinite(a)):
            raise ValueError(f"strokes.{k} contains NaN or infinite values")
    if stroke_width is None:
        for i, c in enumerate(strokes.chains()):
            w = 2.0 * float(strokes.radius[c].mean())
            if not w > 0:
                raise ValueError(f"stroke width of chain {i} is {w} (strokes.radius); it must be > 0, "
                                 f"or pass stroke_width")


def _width(w: float) -> str:
    s = _fmt(w, 3)
    return s if s != "0" else f"{w:.3g}"


#: plotter layer id -> name (vpype reads each as a layer; Inkscape shows them as layers)
LAYER_NAMES = {1: "outlines", 2: "detail", 3: "hatching"}
#: preview colour of each plotter layer in ``width_mode="pen"``
LAYER_COLORS = {1: "#000000", 2: "#1f5fbf", 3: "#b03a2e"}
#: pen width (mm) of SVG written with a paper size, unless another is given
DEFAULT_PEN_WIDTH_MM = 0.3
WIDTH_MODES = ("pen", "variable")
_WARNED: set = set()
#: fraction of the longer image side below which an outline chain counts as fine detail
DETAIL_FRACTION = 0.08


def parse_layers(layers):
    """``layers`` as given to :func:`to_svg`: None, ``"one"``, ``"all"``, names (a sequence or a
    comma-separated string of ``outlines``, ``detail``, ``hatching``) or a per-stroke int array.

    Returns ``None`` (automatic), ``"one"``, a sorted tuple of layer ids, or the int array.
    """
    if layers is None or (isinstance(layers, str) and layers.strip().lower() in ("one", "single")):
        return None if layers is None else "one"
    if isinstance(layers, str):
        if layers.strip().lower() == "all":
            return tuple(sorted(LAYER_NAMES))
        layers = [x for x in layers.replace(" ", "").split(",") if x]
    if isinstance(layers, np.ndarray) and np.issubdtype(layers.dtype, np.integer):
        return layers
    names = list(layers)
    if names and all(isinstance(x, str) for x in names):
        ids = {v: k for k, v in LAYER_NAMES.items()}
        bad = [x for x in names if x.lower() not in ids]
        if bad:
            raise ValueError(f"layers must be 'one', 'all' or names among {', '.join(LAYER_NAMES.values())}, "
                             f"got {', '.join(map(repr, bad))}")
        return tuple(sorted({ids[x.lower()] for x in names}))
    return np.asarray(layers)


def assign_layers(strokes: StrokeSet, *, detail_length: float) -> np.ndarray:
    """Per-stroke plotter layer: strokes with a layer (1, 2, 3) keep it; unassigned chains
    (layer 0) become outlines (1), or fine detail (2) when shorter than ``detail_length`` px."""
    lay = strokes.layer.copy()
    if not len(strokes):
        return lay
    seg_len = strokes.lengths(samples=8)
    for c in strokes.chains():
        if lay[c[0]] == 0:
            lay[c] = 2 if float(seg_len[c].sum()) < detail_length else 1
    return lay


def to_svg(strokes: StrokeSet, width: int, height: int, *, paper: str | None = None,
           paper_size_mm=None, margin_mm: float = 10.0, precision: int = 2,
           layers=None, stroke_width: float | None = None, pen_width_mm: float | None = None,
           width_mode: str | None = None, detail_length: float | None = None, order: bool = True,
           title: str = "sketchify") -> tuple[str, dict]:
    """SVG text for a stroke set (and a report with the pen travel before/after ordering).

    One ``<path>`` per chain with ``M x y Q x1 y1 x2 y2 ...`` commands; round caps and joins.
    The ``viewBox`` is in source pixels; ``paper`` (``a4``, ``a3``, ``letter``, ...) or
    ``paper_size_mm=(w, h)`` sets a physical size in millimetres and fits the drawing inside
    the margins, centred and aspect-preserving (portrait or landscape, whichever fits better).
    Numbers have fixed ``precision``; no timestamps: the same input gives the same bytes.

    Widths (``width_mode``): ``"pen"`` (the default with a paper size) draws every path with
    one pen of ``pen_width_mm`` (default 0.3 mm; without a paper size 1 px = 1/96 inch) and
    colours each layer with its preview colour (:data:`LAYER_COLORS`); the ``<desc>`` and the
    layers' ``data-pen-width-mm`` state the width in mm. ``"variable"`` (the default without a
    paper size) gives each path twice its chain's mean radius (or ``stroke_width`` px for all)
    and the strokes' own colours. In pen mode, paths much wider than the pen (blobs: over 4 px
    and over 3 pens wide) are counted (``report["wide_paths"]``) and a warning says so once.

    Args:
        layers: ``None`` (automatic: with a paper size the plotter layers, else one layer),
            ``"one"``, ``"all"``, layer names to keep (``"outlines,hatching"`` or a list among
            :data:`LAYER_NAMES`: outlines, fine ``detail`` = chains shorter than
            ``detail_length`` px (default 8% of the longer side), ``hatching`` = strokes whose
            ``layer`` is 3), or an (N,) int array of per-stroke layers. Each layer becomes an
            Inkscape layer (``<g inkscape:groupmode="layer" inkscape:label=...>``), ordered
            for the pen separately.
        pen_width_mm: the pen, mm (> 0); only with ``width_mode="pen"``.
        width_mode: ``"pen"`` or ``"variable"`` (see above).
    """
    if not isinstance(width, (int, np.integer)) or not isinstance(height, (int, np.integer)) or width < 1 or height < 1:
        raise ValueError(f"width and height must be positive integers, got {width!r}, {height!r}")
    if not isinstance(precision, int) or not 0 <= precision <= 6:
        raise ValueError(f"precision must be an integer in [0, 6], got {precision!r}")
    _check_writable(strokes, stroke_width, paper_size_mm)
    physical = paper is not None or paper_size_mm is not None
    if width_mode is None:
        width_mode = "pen" if physical and stroke_width is None else "variable"
    if width_mode not in WIDTH_MODES:
        raise ValueError(f"width_mode must be 'pen' or 'variable', got {width_mode!r}")
    if pen_width_mm is not None:
        _positive(pen_width_mm, "pen_width_mm")
        if width_mode != "pen":
            raise ValueError("pen_width_mm needs width_mode='pen'")
    if width_mode == "pen" and stroke_width is not None:
        raise ValueError("give stroke_width (px, width_mode='variable') or pen_width_mm (width_mode='pen'), not both")
    if detail_length is not None:
        _positive(detail_length, "detail_length")
    sel = parse_layers(layers)
    if sel is None:
        sel = tuple(sorted(LAYER_NAMES)) if physical else "one"
    size_attr = f'width="{width}" height="{height}"'
    transform = ""
    mm_per_unit = 25.4 / 96  # CSS px
    if physical:
        if paper is not None:
            key = str(paper).lower()
            if key not in PAPER_SIZES_MM:
                raise ValueError(f"paper must be one of {', '.join(map(repr, PAPER_SIZES_MM))}, got {paper!r}")
            pw, ph = PAPER_SIZES_MM[key]
            if (width > height) != (pw > ph):
                pw, ph = ph, pw  # landscape drawing on landscape paper
        else:
            pw, ph = map(float, paper_size_mm)
        if not (margin_mm >= 0 and 2 * margin_mm < min(pw, ph)):
            raise ValueError(f"margin_mm must be >= 0 and leave room on the paper, got {margin_mm!r}")
        s = min((pw - 2 * margin_mm) / width, (ph - 2 * margin_mm) / height)
        ox = (pw - s * width) / 2
        oy = (ph - s * height) / 2
        size_attr = f'width="{_fmt(pw, 3)}mm" height="{_fmt(ph, 3)}mm"'
        view = f"0 0 {_fmt(pw, 3)} {_fmt(ph, 3)}"
        transform = f' transform="translate({_fmt(ox, 4)} {_fmt(oy, 4)}) scale({_fmt(s, 6)})"'
        mm_per_unit = float(_fmt(s, 6))
    else:
        view = f"0 0 {width} {height}"
    pen_mm = (DEFAULT_PEN_WIDTH_MM if pen_width_mm is None else float(pen_width_mm)) if width_mode == "pen" else None
    # layers: per-stroke ids, which to write, their labels
    if isinstance(sel, str):  # one layer, as before: "layer 0"
        lay = np.zeros(len(strokes), np.int64)
        labels = {0: "layer 0"}
    elif isinstance(sel, tuple):
        dl = DETAIL_FRACTION * max(width, height) if detail_length is None else float(detail_length)
        lay = assign_layers(strokes, detail_length=dl)
        keep = np.isin(lay, sel)
        strokes, lay = strokes.subset(np.flatnonzero(keep)), lay[keep]
        labels = {k: LAYER_NAMES[k] for k in sel}
    else:
        lay = np.asarray(sel)
        if lay.shape != (len(strokes),):
            raise ValueError(f"layers must have shape ({len(strokes)},), got {lay.shape}")
        labels = {int(k): f"layer {int(k)}" for k in np.unique(lay)}
    report = {"travel_before": 0.0, "travel_after": 0.0}
    by_layer: dict[int, StrokeSet] = {}
    if len(strokes):
        chains = strokes.chains()
        firsts = lay[[c[0] for c in chains]]
        for k in sorted(set(int(x) for x in firsts)):
            sub = strokes.subset(np.concatenate([c for c, f in zip(chains, firsts) if f == k]))
            if order:
                sub, rep = order_chains(sub)
                report["travel_before"] += rep["travel_before"]
                report["travel_after"] += rep["travel_after"]
            by_layer[k] = sub
    f = lambda v: _fmt(v, precision)  # noqa: E731
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" '
           f'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           f'{size_attr} viewBox="{view}">',
           f"<title>{xml_escape(str(title))}</title>"]
    pen_px = None
    if pen_mm is not None:
        pen_px = pen_mm / mm_per_unit
        where = "source pixels scaled to mm by the drawing group's transform" if physical else "CSS px (1/96 in)"
        out.append(f"<desc>units: mm; pen width {_fmt(pen_mm, 4)} mm on every path (coordinates in {where})</desc>")
    drawing_open = (f'<g id="drawing{{}}" data-source-size="{width} {height}" fill="none" '
                    f'stroke-linecap="round" stroke-linejoin="round"{transform}>')
    nested = isinstance(sel, str) or not isinstance(sel, tuple)  # "one" / int array: as before
    if nested:  # the layer groups inside the drawing group
        out.append(drawing_open.format(""))
    n_paths, wide, widest = 0, 0, 0.0
    for k in sorted(by_layer):
        sub = by_layer[k]
        pen_attr = f' data-pen-width-mm="{_fmt(pen_mm, 4)}"' if pen_mm is not None else ""
        # plotter layers are top-level groups (vpype reads only those as layers; Inkscape too),
        # each holding its own drawing group with the transform
        out.append(f'<g inkscape:groupmode="layer" inkscape:label="{labels.get(k, f"layer {k}")}" '
                   f'id="layer{k}"{pen_attr}>')
        if not nested:
            out.append(drawing_open.format(f"-{k}"))
        for c in sub.chains():
            ctrl = sub.control[c]
            d = [f"M{f(ctrl[0, 0, 0])} {f(ctrl[0, 0, 1])}"]
            for seg in ctrl:
                d.append(f"Q{f(seg[1, 0])} {f(seg[1, 1])} {f(seg[2, 0])} {f(seg[2, 1])}")
            own = 2.0 * float(sub.radius[c].mean())
            if pen_px is not None:
                sw = pen_px
                col = LAYER_COLORS.get(k, _hex(sub.color[c[0]]))
                extra = ""
                if k != 3 and own > 4.0 and own * mm_per_unit > 3 * pen_mm:
                    wide += 1
                    widest = max(widest, own * mm_per_unit)
            else:
                sw = stroke_width if stroke_width is not None else own
                col = _hex(sub.color[c[0]])
                op = float(sub.opacity[c].mean())
                extra = f' stroke-opacity="{_fmt(op, 3)}"' if op < 0.999 else ""
            sw_text = _fmt(sw, 5) if pen_px is not None else _width(sw)
            out.append(f'<path d="{" ".join(d)}" stroke="{col}" stroke-width="{sw_text}"{extra}/>')
            n_paths += 1
        if not nested:
            out.append("</g>")
        out.append("</g>")
    if nested:
        out.append("</g>")
    elif not by_layer:  # nothing drawn: still say the source size
        out.append(drawing_open.format("") + "</g>")
    out.append("</svg>")
    who = strokes.meta.get("style")
    who = f"style {who!r}" if who else "this drawing"
    if wide and who not in _WARNED:  # once per style and process (a batch says it once)
        import warnings

        _WARNED.add(who)
        warnings.warn(f"{who}: some paths are filled areas much wider than the {_fmt(pen_mm, 4)} mm pen; "
                      f"the pen draws only their centre lines (width_mode='variable' keeps their widths)",
                      UserWarning, stacklevel=2)
    report.update(paths=n_paths, segments=sum(len(v) for v in by_layer.values()), wide_paths=wide,
                  widest_mm=round(widest, 3), layers=[labels.get(k, f"layer {k}") for k in sorted(by_layer)],
                  pen_width_mm=pen_mm)
    return "\n".join(out) + "\n", report


def write_svg(path, strokes: StrokeSet, width: int, height: int, *, protect=(), **kw) -> dict:
    """Write :func:`to_svg` output atomically (:func:`sketchcore.atomic_write_text`; never over
    a path in ``protect``); returns its report plus ``bytes``."""
    from sketchcore import atomic_write_text

    text, rep = to_svg(strokes, width, height, **kw)
    atomic_write_text(path, text, protect=protect)
    rep["bytes"] = len(text.encode("utf-8"))
    return rep


# --------------------------------------------------------------------------------------------
# reading SVG
# --------------------------------------------------------------------------------------------

class SVGReadError(ValueError):
    """An SVG file or text that :func:`read_svg` cannot read; says which source and why.

    Attributes:
        source: the file name (or ``"<text>"`` for SVG given as a string or bytes).
        reason: what is wrong with it.
    """

    def __init__(self, source, reason: str):
        self.source = str(source)
        self.reason = reason
        super().__init__(f"cannot read SVG {self.source}: {reason}")


class _Bad(Exception):
    """Internal: a malformed value; turned into :class:`SVGReadError` with the source name."""


_SVG_NS = "http://www.w3.org/2000/svg"
_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NUM_RE = re.compile(_NUM)
_WSP_RE = re.compile(r"[ \t\r\n\f]*")
_SEP_RE = re.compile(r"[ \t\r\n\f]*,?[ \t\r\n\f]*")
_CMD_RE = re.compile(r"[MmLlHhVvCcSsQqTtAaZz]")
_FLAG_RE = re.compile(r"[01]")
_LEN_RE = re.compile(r"\s*(" + _NUM + r")\s*(px|mm|cm|in|pt|pc|em|ex|%)?\s*\Z", re.I)
_UNITS = {"": 1.0, "px": 1.0, "mm": 96 / 25.4, "cm": 96 / 2.54, "in": 96.0, "pt": 96 / 72,
          "pc": 16.0, "em": 16.0, "ex": 8.0}
_ARGS = {"m": 2, "l": 2, "h": 1, "v": 1, "c": 6, "s": 4, "q": 4, "t": 2, "a": 7}
_CONTAINERS = {"svg", "g", "a", "switch"}
_SHAPES = {"path", "line", "polyline", "polygon", "rect", "circle", "ellipse"}
_PAINT_PROPS = {"stroke", "fill", "stroke-width", "stroke-opacity", "opacity", "display"}
_MAX_SUB = 256  # most quadratics one cubic or arc becomes


def _finite(v: float, what: str) -> float:
    if not math.isfinite(v):
        raise _Bad(f"{what} is not a finite number")
    return v


def _length(value, what: str, ref: float | None = None) -> float:
    """A number with an optional CSS unit, in user units (px); ``%`` is relative to ``ref``."""
    m = _LEN_RE.match(str(value))
    if not m:
        raise _Bad(f"malformed {what} {value!r}")
    v = _finite(float(m.group(1)), f"{what} {value!r}")
    unit = (m.group(2) or "").lower()
    if unit == "%":
        if ref is None:
            raise _Bad(f"{what} {value!r}: a percentage needs a viewBox")
        return v / 100.0 * ref
    return v * _UNITS[unit]


def _numbers(text: str, what: str) -> list[float]:
    """Numbers separated by whitespace and/or commas (``points``, ``viewBox``), strictly."""
    out, i, n = [], _WSP_RE.match(text).end(), len(text)
    while i < n:
        m = _NUM_RE.match(text, i)
        if not m:
            raise _Bad(f"malformed {what} near {text[i:i + 12]!r}")
        out.append(_finite(float(m.group()), f"a number in {what}"))
        j = _SEP_RE.match(text, m.end()).end()
        if j == m.end() and j < n and not text[j] in "+-.":
            raise _Bad(f"malformed {what} near {text[j:j + 12]!r}")
        if j >= n and "," in text[m.end():]:
            raise _Bad(f"malformed {what}: trailing comma")
        i = j
    return out


# affine transforms as 3x3 matrices (row vectors: [x y 1] @ M.T would be confusing; columns here)
def _mat(a, b, c, d, e, f) -> np.ndarray:
    return np.array([[a, c, e], [b, d, f], [0.0, 0.0, 1.0]])


_TF_RE = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^()]*)\)\s*,?", re.S)
_TF_ARGS = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3), "skewX": (1,), "skewY": (1,)}


def _transform(text: str) -> np.ndarray:
    """The ``transform`` attribute as a 3x3 matrix; malformed lists raise."""
    M, i, n = np.eye(3), 0, len(text)
    while _WSP_RE.match(text, i).end() < n:
        m = _TF_RE.match(text, i)
        if not m:
            raise _Bad(f"malformed transform near {text[i:i + 20]!r}")
        name, args = m.group(1), _numbers(m.group(2), f"transform {m.group(1)}()")
        if len(args) not in _TF_ARGS[name]:
            raise _Bad(f"transform {name}() takes {' or '.join(map(str, _TF_ARGS[name]))} numbers, got {len(args)}")
        if name == "matrix":
            T = _mat(*args)
        elif name == "translate":
            T = _mat(1, 0, 0, 1, args[0], args[1] if len(args) > 1 else 0.0)
        elif name == "scale":
            T = _mat(args[0], 0, 0, args[1] if len(args) > 1 else args[0], 0, 0)
        elif name == "rotate":
            a = math.radians(args[0])
            T = _mat(math.cos(a), math.sin(a), -math.sin(a), math.cos(a), 0, 0)
            if len(args) == 3:
                T = _mat(1, 0, 0, 1, args[1], args[2]) @ T @ _mat(1, 0, 0, 1, -args[1], -args[2])
        elif name == "skewX":
            T = _mat(1, 0, math.tan(math.radians(args[0])), 1, 0, 0)
        else:
            T = _mat(1, math.tan(math.radians(args[0])), 0, 1, 0, 0)
        M = M @ T
        i = m.end()
    if not np.all(np.isfinite(M)):
        raise _Bad(f"transform {text!r} is not finite")
    return M


def _arc_center(p0, rx, ry, phi_deg, fa, fs, p1):
    """SVG endpoint arc -> ('E', centre, rx, ry, phi, theta1, dtheta, p0, p1), or a line (SVG F.6.5)."""
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0:
        return ("L", p0, p1)
    phi = math.radians(phi_deg % 360.0)
    cph, sph = math.cos(phi), math.sin(phi)
    dx2, dy2 = (p0[0] - p1[0]) / 2, (p0[1] - p1[1]) / 2
    x1p, y1p = cph * dx2 + sph * dy2, -sph * dx2 + cph * dy2
    lam = (x1p / rx) * (x1p / rx) + (y1p / ry) * (y1p / ry)
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    ra, rb, rc = rx * ry, rx * y1p, ry * x1p
    num = ra * ra - rb * rb - rc * rc
    den = rb * rb + rc * rc
    coef = math.sqrt(max(0.0, num / den)) if den > 0 else 0.0
    if fa == fs:
        coef = -coef
    cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx
    cx = cph * cxp - sph * cyp + (p0[0] + p1[0]) / 2
    cy = sph * cxp + cph * cyp + (p0[1] + p1[1]) / 2
    ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
    vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
    th1 = math.atan2(uy, ux)
    dth = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
    if not fs and dth > 0:
        dth -= 2 * math.pi
    elif fs and dth < 0:
        dth += 2 * math.pi
    return ("E", (cx, cy), rx, ry, phi, th1, dth, p0, p1)


def _parse_d(d: str) -> list[list[tuple]]:
    """Path data -> subpaths, each a list of absolute segments (strict SVG 1.1 grammar).

    Segments: ``("L", p0, p1)``, ``("Q", p0, p1, p2)``, ``("C", p0, p1, p2, p3)`` and
    ``("E", centre, rx, ry, phi, theta1, dtheta, p0, p1)`` for elliptical arcs.
    """
    n = len(d)
    i = _WSP_RE.match(d).end()
    subs: list[list[tuple]] = []
    cur = start = None
    prev = None  # (command letter, last control point) for S / T reflection
    need_sub = False

    def err(pos, what):
        near = f"near {d[pos:pos + 16]!r}" if pos < n else "at the end"
        return _Bad(f"malformed path data {d[:40]!r}{'...' if n > 40 else ''} at character {pos} {near}: {what}")

    def number(pos, flag=False):
        m = (_FLAG_RE if flag else _NUM_RE).match(d, pos)
        if not m:
            raise err(pos, "expected a flag (0 or 1)" if flag else "expected a number")
        v = float(m.group())
        if not math.isfinite(v):
            raise err(pos, "number out of range")
        return v, m.end()

    while i < n:
        m = _CMD_RE.match(d, i)
        if not m:
            raise err(i, "expected a command letter")
        cmd = m.group()
        lc, rel = cmd.lower(), cmd.islower()
        if cur is None and lc != "m":
            raise err(i, "path data must begin with M or m")
        i = _WSP_RE.match(d, m.end()).end()
        if lc == "z":
            if subs and subs[-1] and cur != start:
                subs[-1].append(("L", cur, start))
            cur, prev, need_sub = start, None, True
            continue
        k = _ARGS[lc]
        first = True
        while True:
            args = []
            for a in range(k):
                if a:
                    i = _SEP_RE.match(d, i).end()
                v, i = number(i, flag=(lc == "a" and a in (3, 4)))
                args.append(v)
            ox, oy = cur if (rel and cur is not None) else (0.0, 0.0)
            if lc == "m" and first:
                cur = start = (args[0] + ox, args[1] + oy)
                subs.append([])
                prev, need_sub = None, False
            else:
                if need_sub:
                    subs.append([])
                    need_sub = False
                seg_cmd = "l" if lc == "m" else lc
                pts = [(args[j] + ox, args[j + 1] + oy) for j in range(0, len(args) - 1, 2)]
                if seg_cmd == "l":
                    subs[-1].append(("L", cur, pts[0])); nxt, prev = pts[0], None
                elif seg_cmd == "h":
                    nxt = (args[0] + ox, cur[1]); subs[-1].append(("L", cur, nxt)); prev = None
                elif seg_cmd == "v":
                    nxt = (cur[0], args[0] + (cur[1] if rel else 0.0)); subs[-1].append(("L", cur, nxt)); prev = None
                elif seg_cmd == "c":
                    subs[-1].append(("C", cur, pts[0], pts[1], pts[2])); nxt, prev = pts[2], ("c", pts[1])
                elif seg_cmd == "s":
                    c1 = (2 * cur[0] - prev[1][0], 2 * cur[1] - prev[1][1]) if prev and prev[0] == "c" else cur
                    subs[-1].append(("C", cur, c1, pts[0], pts[1])); nxt, prev = pts[1], ("c", pts[0])
                elif seg_cmd == "q":
                    subs[-1].append(("Q", cur, pts[0], pts[1])); nxt, prev = pts[1], ("q", pts[0])
                elif seg_cmd == "t":
                    c1 = (2 * cur[0] - prev[1][0], 2 * cur[1] - prev[1][1]) if prev and prev[0] == "q" else cur
                    subs[-1].append(("Q", cur, c1, pts[0])); nxt, prev = pts[0], ("q", c1)
                else:  # arc
                    nxt = (args[5] + ox, args[6] + oy)
                    if nxt != cur:
                        subs[-1].append(_arc_center(cur, args[0], args[1], args[2], args[3], args[4], nxt))
                    prev = None
                cur = nxt
            first = False
            j = _SEP_RE.match(d, i).end()
            if j < n and (d[j].isdigit() or d[j] in "+-."):
                i = j
                continue
            if "," in d[i:j]:
                raise err(i, "a comma must be followed by a number")
            i = j
            break
    return [s for s in subs if s]


def _cubic_quads(P: np.ndarray, tol: float) -> np.ndarray:
    """Cubic (4, 2) -> (n, 3, 2) quadratics within ``tol`` (midpoint approximation, uniform split).

    The error of one quadratic is at most sqrt(3)/36 |P3 - 3 P2 + 3 P1 - P0| and falls as
    1/n^3 when the cubic is cut into n equal pieces.
    """
    third = float(np.hypot(*(P[3] - 3 * P[2] + 3 * P[1] - P[0])))
    if not math.isfinite(third):
        raise _Bad("cubic coordinates are too large")
    n = int(min(_MAX_SUB, max(1, math.ceil((math.sqrt(3) / 36 * third / tol) ** (1 / 3)))))
    a, b = np.arange(n) / n, np.arange(1, n + 1) / n
    Q = _cubic_piece(P, a, b)  # (n, 4, 2)
    out = np.stack([Q[:, 0], (3 * (Q[:, 1] + Q[:, 2]) - Q[:, 0] - Q[:, 3]) / 4, Q[:, 3]], 1)
    out[0, 0], out[-1, 2] = P[0], P[3]
    return out


def _cubic_piece(P, a, b):
    """Control points (n, 4, 2) of the cubic P restricted to each [a_k, b_k] (blossoming)."""
    def blossom(*ts):
        q = np.broadcast_to(P, (len(a), 4, 2))
        for t in ts:
            t = t[:, None, None]
            q = (1 - t) * q[:, :-1] + t * q[:, 1:]
        return q[:, 0]
    return np.stack([blossom(a, a, a), blossom(a, a, b), blossom(a, b, b), blossom(b, b, b)], 1)


def _arc_quads(seg, M: np.ndarray, tol: float) -> np.ndarray:
    """Elliptical arc through the affine map M -> (n, 3, 2) quadratics within ``tol``."""
    _, c, rx, ry, phi, th1, dth, p0, p1 = seg
    R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    A = M[:2, :2] @ R @ np.diag([rx, ry])
    ctr = M[:2, :2] @ np.asarray(c) + M[:2, 2]
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(ctr))):
        raise _Bad("arc coordinates are not finite")
    r = float(np.linalg.norm(A, 2))
    n = max(1, math.ceil(abs(dth) / (math.pi / 4)))
    while n < _MAX_SUB:  # radial error of one quadratic of half-angle h: r (cos h + 1/cos h)/2 - r
        h = abs(dth) / n / 2
        if r * ((math.cos(h) + 1 / math.cos(h)) / 2 - 1) <= tol:
            break
        n *= 2
    n = min(n, _MAX_SUB)
    t = th1 + dth * np.arange(n + 1) / n
    h = dth / n / 2
    ends = np.stack([np.cos(t), np.sin(t)], 1)
    mids = np.stack([np.cos(t[:-1] + h), np.sin(t[:-1] + h)], 1) / math.cos(h)
    unit = np.stack([ends[:-1], mids, ends[1:]], 1)  # (n, 3, 2) on the unit circle
    out = unit @ A.T + ctr
    out[0, 0] = M[:2, :2] @ np.asarray(p0) + M[:2, 2]
    out[-1, 2] = M[:2, :2] @ np.asarray(p1) + M[:2, 2]
    return out


def _to_quads(subpath, M: np.ndarray, tol: float) -> np.ndarray:
    """One subpath's segments through transform M -> (k, 3, 2) quadratics (float64)."""
    lin, off = M[:2, :2], M[:2, 2]
    tr = lambda *ps: np.asarray(ps, np.float64) @ lin.T + off  # noqa: E731
    out = []
    for seg in subpath:
        kind = seg[0]
        if kind == "E":
            out.append(_arc_quads(seg, M, tol))
            continue
        P = tr(*seg[1:])
        if not np.all(np.isfinite(P)):
            raise _Bad("coordinates are not finite after the transform")
        if kind == "L":
            out.append(np.stack([P[0], (P[0] + P[1]) / 2, P[1]])[None])
        elif kind == "Q":
            out.append(P[None])
        else:
            out.append(_cubic_quads(P, tol))
    return np.concatenate(out)


def _style(el) -> dict:
    """Presentation attributes overridden by the ``style`` attribute (local names, no CSS sheets)."""
    props = {k: v for k, v in el.attrib.items() if "}" not in k}
    for decl in props.pop("style", "").split(";"):
        if ":" in decl:
            k, v = decl.split(":", 1)
            props[k.strip().lower()] = v.replace("!important", "").strip()
    unset = ("inherit", "initial", "unset", "")  # for paint properties: take the inherited value
    return {k: v.strip() for k, v in props.items() if k not in _PAINT_PROPS or v.strip().lower() not in unset}


def _opacity(v, what) -> float:
    v = str(v).strip()
    x = _length(v[:-1], what) / 100 if v.endswith("%") else _length(v, what)
    return float(min(1.0, max(0.0, x)))


def _color(v):
    """RGB in [0, 1] and alpha, or None for ``none``; unknown paints (gradients, ...) are black."""
    from svgelements import Color

    if v.lower() == "none":
        return None
    try:
        c = Color(v)
    except Exception:  # noqa: BLE001 -- svgelements raises assorted errors on odd paints; CSS says: default
        return (0.0, 0.0, 0.0), 1.0
    if c.value is None:
        return None
    return (c.red / 255, c.green / 255, c.blue / 255), float(c.opacity)


def _shape_subpaths(tag, a, vb) -> list[list[tuple]]:
    """Geometry of one basic shape or path element as subpaths of absolute segments."""
    vw, vh = (vb[2], vb[3]) if vb else (None, None)
    diag = math.hypot(vw, vh) / math.sqrt(2) if vb else None
    L = lambda k, ref=None, default="0": _length(a.get(k, default), f"{tag} {k}", ref)  # noqa: E731
    if tag == "path":
        if "d" not in a:
            raise _Bad("a <path> has no d attribute")
        return _parse_d(a["d"])
    if tag == "line":
        return [[("L", (L("x1", vw), L("y1", vh)), (L("x2", vw), L("y2", vh)))]]
    if tag in ("polyline", "polygon"):
        if "points" not in a:
            raise _Bad(f"a <{tag}> has no points attribute")
        v = _numbers(a["points"], f"{tag} points")
        if len(v) % 2:
            raise _Bad(f"{tag} points has an odd count of numbers ({len(v)})")
        pts = [(v[j], v[j + 1]) for j in range(0, len(v), 2)]
        if tag == "polygon" and len(pts) > 1 and pts[-1] != pts[0]:
            pts.append(pts[0])
        segs = [("L", p, q) for p, q in zip(pts[:-1], pts[1:])]
        return [segs] if segs else []
    if tag in ("circle", "ellipse"):
        cx, cy = L("cx", vw), L("cy", vh)
        if tag == "circle":
            rx = ry = L("r", diag)
        else:
            rx = L("rx", vw) if a.get("rx", "auto") != "auto" else None
            ry = L("ry", vh) if a.get("ry", "auto") != "auto" else None
            rx, ry = (ry if rx is None else rx), (rx if ry is None else ry)
            if rx is None:
                return []
        if rx < 0 or ry < 0:
            raise _Bad(f"<{tag}> has a negative radius")
        if rx == 0 or ry == 0:
            return []
        p = (cx + rx, cy)
        return [[("E", (cx, cy), rx, ry, 0.0, 0.0, 2 * math.pi, p, p)]]
    # rect
    x, y, w, h = L("x", vw), L("y", vh), L("width", vw), L("height", vh)
    if w < 0 or h < 0:
        raise _Bad("<rect> has a negative width or height")
    if w == 0 or h == 0:
        return []
    rx = L("rx", vw) if "rx" in a else None
    ry = L("ry", vh) if "ry" in a else None
    rx, ry = (ry if rx is None else rx) or 0.0, (rx if ry is None else ry) or 0.0
    rx, ry = min(abs(rx), w / 2), min(abs(ry), h / 2)
    if rx == 0 or ry == 0:
        c = [(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)]
        return [[("L", p, q) for p, q in zip(c[:-1], c[1:])]]
    segs, q = [], math.pi / 2
    corners = [((x + w - rx, y + ry), -q), ((x + w - rx, y + h - ry), 0.0), ((x + rx, y + h - ry), q),
               ((x + rx, y + ry), 2 * q)]
    for k, (c, th) in enumerate(corners):
        a0 = (c[0] + rx * math.cos(th), c[1] + ry * math.sin(th))
        a1 = (c[0] + rx * math.cos(th + q), c[1] + ry * math.sin(th + q))
        if segs or k:
            segs.append(("L", segs[-1][-1], a0))
        segs.append(("E", c, rx, ry, 0.0, th, q, a0, a1))
    segs.append(("L", segs[-1][-1], (x + w - rx, y)))
    return [segs]


def _load(path_or_text):
    """(text or bytes, name) from a file path, SVG text or bytes."""
    if isinstance(path_or_text, (bytes, bytearray, memoryview)):
        return bytes(path_or_text), "<text>"
    if isinstance(path_or_text, str) and (path_or_text.lstrip("\ufeff \t\r\n").startswith("<")
                                          or not path_or_text.strip()):
        return path_or_text, "<text>"
    if not isinstance(path_or_text, (str, os.PathLike)):
        raise TypeError(f"read_svg takes a path, SVG text or bytes, got {type(path_or_text).__name__}")
    p = Path(path_or_text)
    try:
        return p.read_bytes(), str(p)
    except FileNotFoundError:
        raise SVGReadError(p, "no such file (SVG text must start with '<')") from None
    except IsADirectoryError:
        raise SVGReadError(p, "is a directory, not a file") from None
    except OSError as e:
        raise SVGReadError(p, f"cannot open the file ({e.strerror or e})") from None
    except ValueError as e:  # e.g. a NUL byte in the name
        raise SVGReadError(repr(str(path_or_text)[:60]), f"not a valid file name ({e})") from None


def _parse_xml(data, name):
    """Strict, safe XML parse: no DTD entities (billion laughs), no external entities."""
    from xml.etree import ElementTree as ET
    from xml.parsers import expat

    tb = ET.TreeBuilder()
    p = expat.ParserCreate(namespace_separator="}")
    qn = lambda t: "{" + t if "}" in t else t  # noqa: E731

    def forbid(*_):
        raise SVGReadError(name, "entity declarations and external entities are not allowed")

    p.StartElementHandler = lambda tag, attrs: tb.start(qn(tag), {qn(k): v for k, v in attrs.items()})
    p.EndElementHandler = lambda tag: tb.end(qn(tag))
    p.EntityDeclHandler = forbid
    p.UnparsedEntityDeclHandler = forbid
    p.ExternalEntityRefHandler = forbid
    try:
        p.Parse(data, True)
    except expat.ExpatError as e:
        truncated = e.code in (expat.errors.codes[expat.errors.XML_ERROR_NO_ELEMENTS],
                               expat.errors.codes[expat.errors.XML_ERROR_UNCLOSED_TOKEN],
                               expat.errors.codes[expat.errors.XML_ERROR_PARTIAL_CHAR],
                               expat.errors.codes[expat.errors.XML_ERROR_UNCLOSED_CDATA_SECTION])
        what = "truncated or incomplete XML" if truncated else "not well-formed XML"  # those stop at the end
        if isinstance(data, bytes) and not data.lstrip().startswith(b"<") or \
                isinstance(data, str) and not data.lstrip().startswith("<"):
            what = "not XML (it does not start with '<')"
        raise SVGReadError(name, f"{what}: {expat.errors.messages[e.code]} at line {e.lineno}, "
                                 f"column {e.offset}") from None
    except SVGReadError:
        raise
    except (LookupError, UnicodeError, ValueError) as e:  # e.g. an unknown encoding declared
        raise SVGReadError(name, f"cannot decode the XML ({e})") from None
    except RecursionError:
        raise SVGReadError(name, "elements nested too deeply") from None
    return tb.close()


def _local(tag) -> tuple[str, bool]:
    """(local name, whether the element is SVG: SVG namespace or none)."""
    if not isinstance(tag, str):
        return "", False
    if tag.startswith("{"):
        ns, _, loc = tag[1:].partition("}")
        return loc, ns == _SVG_NS
    return tag, True


def read_svg(path_or_text, *, tolerance: float = 0.05) -> tuple[StrokeSet, dict]:
    """Read an SVG file (or SVG text / bytes) into strokes, in pixels.

    Reads Sketchify's own SVG exactly (to the written precision), and general line art such as
    vpype's or Inkscape's: ``<path>`` (absolute and relative ``M L H V C S Q T A Z``),
    ``<line>``, ``<polyline>``, ``<polygon>``, ``<rect>``, ``<circle>``, ``<ellipse>``, inside
    any ``<g>`` (layers) with their ``transform`` s. Lines become quadratics with the control
    point at the middle; cubics and arcs are split into quadratics within ``tolerance`` pixels.
    Every subpath becomes one chain (one ``group`` id). Stroke width, colour and opacity come
    from attributes or ``style`` and are inherited from groups (CSS style sheets, ``<use>``,
    ``<text>``, clipping and markers are ignored); a missing ``stroke-width`` is the SVG
    default of 1 user unit, scaled by the transforms. Skipped as not stroked: elements with
    ``stroke="none"``, filled elements with no ``stroke`` (SVG's default stroke is none) and
    ``display:none``; an element with neither ``stroke`` nor ``fill`` is read as a black stroke
    (hand-written line art).

    Coordinates: the user units of the root ``viewBox`` (its origin moved to 0, 0) — pixels
    for Sketchify's and vpype's files; for a file written by :func:`to_svg` with a paper size,
    the source pixels inside its drawing group (``data-source-size``).

    The XML is parsed strictly and safely: entity declarations (billion laughs) and external
    entities are refused, and truncated XML is an error, never a partial result.

    Args:
        path_or_text: a file path, SVG text (starting with ``<``) or bytes.
        tolerance: most distance (pixels) between a cubic or arc and its quadratics.

    Returns:
        (strokes, {"width", "height"}): the source size in pixels (``data-source-size``, else
        the viewBox, else ``width`` / ``height``; ``None`` when unknown). A valid SVG with no
        strokes gives an empty :class:`StrokeSet`.

    Raises:
        SVGReadError: (a ``ValueError``) naming the file and the reason: missing or empty
        file, not XML, truncated XML, root not ``<svg>``, malformed path data, transform,
        ``viewBox`` or lengths, NaN or infinite numbers.
    """
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be a finite number > 0, got {tolerance!r}")
    data, name = _load(path_or_text)
    if not (data.strip() if isinstance(data, str) else data.strip(b" \t\r\n\x00\xef\xbb\xbf")):
        raise SVGReadError(name, "the file is empty")
    root = _parse_xml(data, name)
    loc, is_svg = _local(root.tag)
    if loc != "svg" or not is_svg:
        raise SVGReadError(name, f"the root element is <{loc or root.tag}>, not <svg>")
    try:
        with np.errstate(all="ignore"):
            return _read_tree(root, tolerance)
    except _Bad as e:
        raise SVGReadError(name, str(e)) from None


def _read_tree(root, tol):
    a = root.attrib
    vb = None
    if "viewBox" in a:
        vb = _numbers(a["viewBox"], "viewBox")
        if len(vb) != 4 or vb[2] <= 0 or vb[3] <= 0:
            raise _Bad(f"viewBox must be 4 numbers with a positive width and height, got {a['viewBox']!r}")
    size = None
    if vb:
        size = (int(round(vb[2])), int(round(vb[3])))
    elif "width" in a and "height" in a and not (a["width"].strip().endswith("%") or a["height"].strip().endswith("%")):
        w, h = _length(a["width"], "svg width"), _length(a["height"], "svg height")
        if w > 0 and h > 0:
            size = (int(round(w)), int(round(h)))
    # the drawing group of to_svg: its coordinates are source pixels
    drawing, draw_ctm = None, None
    stack = [(root, np.eye(3))]
    while stack and drawing is None:
        el, ctm = stack.pop()
        loc, ok = _local(el.tag)
        if not ok or loc not in _CONTAINERS:
            continue
        if el is not root:
            ctm = ctm @ _transform(el.get("transform", ""))
            if loc == "svg":
                ctm = ctm @ _mat(1, 0, 0, 1, _length(el.get("x", "0"), "svg x"), _length(el.get("y", "0"), "svg y"))
        if loc == "g" and "data-source-size" in el.attrib:
            m = re.fullmatch(r"\s*(\d+)\s+(\d+)\s*", el.get("data-source-size"))
            if m and int(m.group(1)) > 0 and int(m.group(2)) > 0:
                drawing, draw_ctm = el, ctm
                size = (int(m.group(1)), int(m.group(2)))
                break
        stack.extend((c, ctm) for c in reversed(list(el)))
    if drawing is not None:
        det = float(np.linalg.det(draw_ctm))
        if not (math.isfinite(det) and abs(det) > 1e-300):
            raise _Bad("the drawing group's transform is singular")
        base = np.linalg.inv(draw_ctm)
    else:
        base = _mat(1, 0, 0, 1, -vb[0], -vb[1]) if vb else np.eye(3)

    ctrls, rads, ops, cols, groups = [], [], [], [], []
    init = {"stroke": "unset", "filled": False, "stroke-width": 1.0, "stroke-opacity": 1.0, "opacity": 1.0}
    stack = [(root, base, init)]
    chain = 0
    while stack:
        el, ctm, inh = stack.pop()
        loc, ok = _local(el.tag)
        if not ok or (loc not in _CONTAINERS and loc not in _SHAPES):
            continue
        st = _style(el)
        if st.get("display", "").lower() == "none":
            continue
        cur = dict(inh)
        if "stroke" in st:
            cur["stroke"] = _color(st["stroke"])
        if "fill" in st:
            cur["filled"] = st["fill"].lower() != "none"
        if "stroke-width" in st:
            sw = _length(st["stroke-width"], "stroke-width", math.hypot(vb[2], vb[3]) / math.sqrt(2) if vb else None)
            if sw < 0:
                raise _Bad(f"stroke-width must be >= 0, got {st['stroke-width']!r}")
            cur["stroke-width"] = sw
        if "stroke-opacity" in st:
            cur["stroke-opacity"] = _opacity(st["stroke-opacity"], "stroke-opacity")
        if "opacity" in st:
            cur["opacity"] = inh["opacity"] * _opacity(st["opacity"], "opacity")
        if el is drawing:
            ctm = np.eye(3)
        elif el is not root:
            ctm = ctm @ _transform(st.get("transform", el.get("transform", "")))
        if loc in _CONTAINERS:
            if loc == "svg" and el is not root:
                ctm = ctm @ _mat(1, 0, 0, 1, _length(el.get("x", "0"), "svg x"), _length(el.get("y", "0"), "svg y"))
            stack.extend((c, ctm, cur) for c in reversed(list(el)))
            continue
        subs = _shape_subpaths(loc, st, vb)
        if not subs or cur["stroke"] is None or (cur["stroke"] == "unset" and cur["filled"]):
            continue  # not stroked: stroke="none", or only a fill (SVG's default stroke is none)
        rgb, alpha = ((0.0, 0.0, 0.0), 1.0) if cur["stroke"] == "unset" else cur["stroke"]
        op = cur["stroke-opacity"] * cur["opacity"] * alpha
        scale = math.sqrt(abs(float(np.linalg.det(ctm[:2, :2]))))
        r = cur["stroke-width"] * scale / 2
        if not math.isfinite(r):
            raise _Bad("stroke width is not finite after the transform")
        for sub in subs:
            q = _to_quads(sub, ctm, tol)
            ctrls.append(q)
            k = len(q)
            rads.append(np.full((k, 2), r))
            ops.append(np.full((k, 2), op))
            cols.append(np.tile(rgb, (k, 1)))
            groups.append(np.full(k, chain, np.int64))
            chain += 1
    info = {"width": size[0] if size else None, "height": size[1] if size else None}
    if not ctrls:
        return StrokeSet.empty(), info
    ctrl = np.concatenate(ctrls)
    rad = np.concatenate(rads)
    lim = float(np.finfo(np.float32).max) / 4
    if not (np.all(np.abs(ctrl) < lim) and np.all(rad < lim)):
        raise _Bad("coordinates or stroke widths are not finite or too large")
    return (StrokeSet(ctrl.astype(np.float32), rad.astype(np.float32), np.concatenate(ops).astype(np.float32),
                      np.concatenate(cols).astype(np.float32), np.concatenate(groups)), info)
