"""The SVG writer: plotter-ready SVG, one ``<path>`` per chain (``M ... Q ...``), byte-stable.

:func:`to_svg` runs in named steps, each below it in this file:

1. :func:`_check_options` refuses bad arguments before anything is written;
2. :func:`_page` fits the drawing on the paper (or keeps it in pixels);
3. :func:`_split_layers` gives every stroke its layer (:func:`assign_layers`, :func:`parse_layers`);
4. :func:`_order_layers` orders each layer for the pen (:func:`vectorize._order.order_chains`);
5. :func:`_document` writes the lines: :func:`_head`, then per layer :func:`_layer_group`, whose
   paths come from :func:`_path`;
6. :func:`_warn_wide` says once per style when filled blobs are drawn with a thin pen.

The paper sizes and the plotter layers (names, preview colours, the fine-detail length) are
defined here; :mod:`vectorize._hatch` and :mod:`vectorize._vpype` use them too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import escape as xml_escape

import numpy as np

from ._order import order_chains
from ._strokes import StrokeSet

__all__ = ["to_svg", "write_svg", "PAPER_SIZES_MM", "LAYER_NAMES", "LAYER_COLORS", "INK_MODES", "DEFAULT_PEN_WIDTH_MM",
           "WIDTH_MODES", "DETAIL_FRACTION", "assign_layers", "parse_layers"]

PAPER_SIZES_MM = {"a3": (297.0, 420.0), "a4": (210.0, 297.0), "a5": (148.0, 210.0),
                  "a6": (105.0, 148.0), "letter": (215.9, 279.4), "legal": (215.9, 355.6)}
#: plotter layer id -> name (vpype reads each as a layer; Inkscape shows them as layers)
LAYER_NAMES = {1: "outlines", 2: "detail", 3: "hatching"}
#: the colour choices of :func:`to_svg` (``ink``)
INK_MODES = (None, "black", "preview")
#: preview colour of each plotter layer in ``width_mode="pen"`` with ``ink="preview"``
LAYER_COLORS = {1: "#000000", 2: "#1f5fbf", 3: "#b03a2e"}
#: pen width (mm) of SVG written with a paper size, unless another is given
DEFAULT_PEN_WIDTH_MM = 0.3
WIDTH_MODES = ("pen", "variable")
#: fraction of the longer image side below which an outline chain counts as fine detail
DETAIL_FRACTION = 0.08
#: the note about blobs wider than the pen comes when more than this share of the paths (and
#: more than 2) are such blobs: one stray blob in an outline drawing is not worth a note
WIDE_SHARE = 0.02
#: who has been warned about blobs wider than the pen (once per style and process)
_WARNED: set = set()


# --------------------------------------------------------------------------------------------
# layers
# --------------------------------------------------------------------------------------------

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


# --------------------------------------------------------------------------------------------
# numbers as text
# --------------------------------------------------------------------------------------------

def _fmt(v: float, precision: int) -> str:
    """``v`` with at most ``precision`` decimals, trailing zeros dropped, never ``-0``."""
    s = f"{v:.{precision}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _hex(rgb) -> str:
    """An RGB colour in [0, 1] as ``#rrggbb``."""
    r, g, b = (int(round(float(np.clip(c, 0, 1)) * 255)) for c in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def _width(w: float) -> str:
    """A stroke width (px) with 3 decimals, or 3 significant digits when that would be 0."""
    s = _fmt(w, 3)
    return s if s != "0" else f"{w:.3g}"


# --------------------------------------------------------------------------------------------
# to_svg and its steps
# --------------------------------------------------------------------------------------------

def to_svg(strokes: StrokeSet, width: int, height: int, *, paper: str | None = None,
           paper_size_mm=None, margin_mm: float = 10.0, precision: int = 2,
           layers=None, stroke_width: float | None = None, pen_width_mm: float | None = None,
           width_mode: str | None = None, detail_length: float | None = None, order: bool = True,
           title: str = "sketchify", ink: str | None = None) -> tuple[str, dict]:
    """SVG text for a stroke set (and a report with the pen travel before/after ordering).

    One ``<path>`` per chain with ``M x y Q x1 y1 x2 y2 ...`` commands; round caps and joins.
    The ``viewBox`` is in source pixels; ``paper`` (``a4``, ``a3``, ``letter``, ...) or
    ``paper_size_mm=(w, h)`` sets a physical size in millimetres and fits the drawing inside
    the margins, centred and aspect-preserving (portrait or landscape, whichever fits better).
    Numbers have fixed ``precision``; no timestamps: the same input gives the same bytes.

    Widths (``width_mode``): ``"pen"`` (the default with a paper size) draws every path with
    one pen of ``pen_width_mm`` (default 0.3 mm; without a paper size 1 px = 1/96 inch) and
    draws in black (``ink="preview"``: each layer in its colour, :data:`LAYER_COLORS`); the ``<desc>`` and the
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
        ink: the stroke colours: ``"black"`` (every path black, as a pen plots it),
            ``"preview"`` (pen mode: each layer in its preview colour, :data:`LAYER_COLORS`, to
            tell the layers apart on screen) or None (the default: black in pen mode, each
            chain's own colour in variable mode, e.g. a painting's).
    """
    if ink not in INK_MODES:
        raise ValueError(f"ink must be one of {', '.join(map(repr, INK_MODES))}, got {ink!r}")
    physical = paper is not None or paper_size_mm is not None
    width_mode = _check_options(strokes, width, height, physical=physical, precision=precision,
                                stroke_width=stroke_width, paper_size_mm=paper_size_mm,
                                pen_width_mm=pen_width_mm, width_mode=width_mode, detail_length=detail_length)
    sel = parse_layers(layers)
    if sel is None:
        sel = tuple(sorted(LAYER_NAMES)) if physical else "one"
    page = _page(width, height, paper, paper_size_mm, margin_mm)
    pen_mm = (DEFAULT_PEN_WIDTH_MM if pen_width_mm is None else float(pen_width_mm)) if width_mode == "pen" else None
    strokes, lay, labels = _split_layers(strokes, sel, width, height, detail_length)
    by_layer, report = _order_layers(strokes, lay, order)
    ink = _Ink(precision, page.mm_per_unit, pen_mm, stroke_width, ink)
    # "one" / an int array: the layer groups inside one drawing group, as before
    nested = isinstance(sel, str) or not isinstance(sel, tuple)
    lines, n_paths, wide, widest = _document(by_layer, labels, page, ink, width, height, title, nested)
    if wide > max(2, WIDE_SHARE * n_paths):
        _warn_wide(strokes.meta.get("style"), pen_mm, wide, n_paths, widest)
    report.update(paths=n_paths, segments=sum(len(v) for v in by_layer.values()), wide_paths=wide,
                  widest_mm=round(widest, 3), layers=[labels.get(k, f"layer {k}") for k in sorted(by_layer)],
                  pen_width_mm=pen_mm)
    return "\n".join(lines) + "\n", report


def write_svg(path, strokes: StrokeSet, width: int, height: int, *, protect=(), **kw) -> dict:
    """Write :func:`to_svg` output atomically (:func:`sketchcore.atomic_write_text`; never over
    a path in ``protect``); returns its report plus ``bytes``."""
    from sketchcore import atomic_write_text

    text, rep = to_svg(strokes, width, height, **kw)
    atomic_write_text(path, text, protect=protect)
    rep["bytes"] = len(text.encode("utf-8"))
    return rep


def _positive(v, name):
    """Refuse ``v`` unless it is a finite number > 0 (not a bool)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(v)) or not float(v) > 0:
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")


def _check_options(strokes, width, height, *, physical, precision, stroke_width, paper_size_mm,
                   pen_width_mm, width_mode, detail_length) -> str:
    """Step 1 of :func:`to_svg`: refuse bad sizes, widths and modes; returns the width mode
    (``"pen"`` with a paper size and no ``stroke_width``, else ``"variable"``, unless given)."""
    if not isinstance(width, (int, np.integer)) or not isinstance(height, (int, np.integer)) or width < 1 or height < 1:
        raise ValueError(f"width and height must be positive integers, got {width!r}, {height!r}")
    if not isinstance(precision, int) or not 0 <= precision <= 6:
        raise ValueError(f"precision must be an integer in [0, 6], got {precision!r}")
    _check_writable(strokes, stroke_width, paper_size_mm)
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
    return width_mode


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


@dataclass(frozen=True)
class _Page:
    """Where the drawing lies: the ``<svg>`` size and ``viewBox``, the drawing group's
    ``transform`` attribute (empty in pixels) and the millimetres of one source pixel."""

    physical: bool
    size_attr: str
    view: str
    transform: str
    mm_per_unit: float


def _page(width, height, paper, paper_size_mm, margin_mm) -> _Page:
    """Step 2 of :func:`to_svg`: the page. Without a paper size, the source pixels (CSS px,
    1/96 in); with one, the paper in mm and the drawing fitted inside the margins, centred,
    turned landscape for a landscape drawing on a named paper."""
    if paper is None and paper_size_mm is None:
        return _Page(False, f'width="{width}" height="{height}"', f"0 0 {width} {height}", "", 25.4 / 96)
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
    return _Page(True, f'width="{_fmt(pw, 3)}mm" height="{_fmt(ph, 3)}mm"', f"0 0 {_fmt(pw, 3)} {_fmt(ph, 3)}",
                 f' transform="translate({_fmt(ox, 4)} {_fmt(oy, 4)}) scale({_fmt(s, 6)})"', float(_fmt(s, 6)))


def _split_layers(strokes, sel, width, height, detail_length):
    """Step 3 of :func:`to_svg`: (strokes, per-stroke layer ids, {id: label}). ``sel`` is
    ``"one"`` (all in ``layer 0``), a tuple of plotter layers to keep (the other strokes are
    dropped) or a per-stroke int array."""
    if isinstance(sel, str):  # one layer, as before: "layer 0"
        return strokes, np.zeros(len(strokes), np.int64), {0: "layer 0"}
    if isinstance(sel, tuple):
        dl = DETAIL_FRACTION * max(width, height) if detail_length is None else float(detail_length)
        lay = assign_layers(strokes, detail_length=dl)
        keep = np.isin(lay, sel)
        return strokes.subset(np.flatnonzero(keep)), lay[keep], {k: LAYER_NAMES[k] for k in sel}
    lay = np.asarray(sel)
    if lay.shape != (len(strokes),):
        raise ValueError(f"layers must have shape ({len(strokes)},), got {lay.shape}")
    return strokes, lay, {int(k): f"layer {int(k)}" for k in np.unique(lay)}


def _order_layers(strokes, lay, order) -> tuple[dict[int, StrokeSet], dict]:
    """Step 4 of :func:`to_svg`: the strokes of each layer (the layer of a chain's first
    stroke), each ordered for the pen on its own when ``order``; and the report's pen travel."""
    report = {"travel_before": 0.0, "travel_after": 0.0}
    by_layer: dict[int, StrokeSet] = {}
    if not len(strokes):
        return by_layer, report
    chains = strokes.chains()
    firsts = lay[[c[0] for c in chains]]
    for k in sorted(set(int(x) for x in firsts)):
        sub = strokes.subset(np.concatenate([c for c, f in zip(chains, firsts) if f == k]))
        if order:
            sub, rep = order_chains(sub)
            report["travel_before"] += rep["travel_before"]
            report["travel_after"] += rep["travel_after"]
        by_layer[k] = sub
    return by_layer, report


@dataclass(frozen=True)
class _Ink:
    """How paths are drawn: with one pen of ``pen_mm`` (pen mode) or, with ``pen_mm`` None,
    each with ``stroke_width`` px or its chain's own width and colour (variable mode)."""

    precision: int
    mm_per_unit: float
    pen_mm: float | None
    stroke_width: float | None
    colours: str | None = None  # to_svg's ``ink``

    @property
    def pen_px(self) -> float | None:
        """The pen's width in source pixels (pen mode), else None."""
        return None if self.pen_mm is None else self.pen_mm / self.mm_per_unit


def _document(by_layer, labels, page: _Page, ink: _Ink, width, height, title, nested):
    """Step 5 of :func:`to_svg`: the SVG's lines. Plotter layers are top-level groups (vpype
    reads only those as layers; Inkscape too), each holding its own drawing group with the
    transform; when ``nested``, the layer groups lie inside one drawing group instead.

    Returns (lines, paths written, wide paths, widest of those in mm)."""
    out = _head(page, ink, title)
    drawing_open = (f'<g id="drawing{{}}" data-source-size="{width} {height}" fill="none" '
                    f'stroke-linecap="round" stroke-linejoin="round"{page.transform}>')
    if nested:
        out.append(drawing_open.format(""))
    n_paths, wide, widest = 0, 0, 0.0
    # the hatching first: the outlines and the detail lie above it on screen and are plotted
    # after it, so the tone never covers a feature line
    for k in sorted(by_layer, key=lambda k: (k != 3, k)):
        pen_attr = f' data-pen-width-mm="{_fmt(ink.pen_mm, 4)}"' if ink.pen_mm is not None else ""
        out.append(f'<g inkscape:groupmode="layer" inkscape:label="{labels.get(k, f"layer {k}")}" '
                   f'id="layer{k}"{pen_attr}>')
        if not nested:
            out.append(drawing_open.format(f"-{k}"))
        paths, blobs = _layer_group(by_layer[k], k, ink)
        out.extend(paths)
        n_paths += len(paths)
        wide += len(blobs)
        widest = max([widest, *blobs])
        if not nested:
            out.append("</g>")
        out.append("</g>")
    if nested:
        out.append("</g>")
    elif not by_layer:  # nothing drawn: still say the source size
        out.append(drawing_open.format("") + "</g>")
    out.append("</svg>")
    return out, n_paths, wide, widest


def _head(page: _Page, ink: _Ink, title) -> list[str]:
    """The XML declaration, the ``<svg>`` element's start, the ``<title>`` and, in pen mode,
    a ``<desc>`` stating the pen width in mm."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" '
           f'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           f'{page.size_attr} viewBox="{page.view}">',
           f"<title>{xml_escape(str(title))}</title>"]
    if ink.pen_mm is not None:
        where = "source pixels scaled to mm by the drawing group's transform" if page.physical else "CSS px (1/96 in)"
        out.append(f"<desc>units: mm; pen width {_fmt(ink.pen_mm, 4)} mm on every path (coordinates in {where})</desc>")
    return out


def _layer_group(sub: StrokeSet, k: int, ink: _Ink) -> tuple[list[str], list[float]]:
    """The ``<path>`` elements of layer ``k``, one per chain, and the widths (mm) of the paths
    that are blobs much wider than the pen (pen mode; hatching, layer 3, never counts)."""
    paths, blobs = [], []
    for c in sub.chains():
        text, own = _path(sub, c, k, ink)
        paths.append(text)
        if ink.pen_mm is not None and k != 3 and own > 4.0 and own * ink.mm_per_unit > 3 * ink.pen_mm:
            blobs.append(own * ink.mm_per_unit)
    return paths, blobs


def _path(sub: StrokeSet, c, k: int, ink: _Ink) -> tuple[str, float]:
    """One chain (stroke indices ``c`` of layer ``k``) as a ``<path>`` element, and the chain's
    own width (px, twice its mean radius). Pen mode: the pen's width and the layer's preview
    colour; variable mode: ``stroke_width`` or the own width, the chain's colour and opacity."""
    f = lambda v: _fmt(v, ink.precision)  # noqa: E731
    ctrl = sub.control[c]
    d = [f"M{f(ctrl[0, 0, 0])} {f(ctrl[0, 0, 1])}"]
    for seg in ctrl:
        d.append(f"Q{f(seg[1, 0])} {f(seg[1, 1])} {f(seg[2, 0])} {f(seg[2, 1])}")
    own = 2.0 * float(sub.radius[c].mean())
    if ink.pen_mm is not None:
        col = LAYER_COLORS.get(k, _hex(sub.color[c[0]])) if ink.colours == "preview" else "#000000"
        sw_text, extra = _fmt(ink.pen_px, 5), ""
    else:
        sw = ink.stroke_width if ink.stroke_width is not None else own
        col = "#000000" if ink.colours == "black" else _hex(sub.color[c[0]])
        op = float(sub.opacity[c].mean())
        sw_text = _width(sw)
        extra = f' stroke-opacity="{_fmt(op, 3)}"' if op < 0.999 else ""
    return f'<path d="{" ".join(d)}" stroke="{col}" stroke-width="{sw_text}"{extra}/>', own


def _warn_wide(style, pen_mm, wide, n_paths, widest) -> None:
    """Step 6 of :func:`to_svg`: warn, once per style and process (a batch says it once), that
    many paths are filled areas the pen draws only along their centre lines, and what to do."""
    who = f"style {style!r}" if style else "this drawing"
    if who in _WARNED:
        return
    import warnings

    _WARNED.add(who)
    warnings.warn(f"{who}: {wide} of {n_paths} paths are filled areas up to {widest:.1f} mm wide; the "
                  f"{_fmt(pen_mm, 4)} mm pen draws only their centre lines (to keep their widths: "
                  f"--width-mode variable, width_mode='variable' in Python; or plot them with a wider "
                  f"pen, --pen-width)", UserWarning, stacklevel=3)  # the caller of to_svg
