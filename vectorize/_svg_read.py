"""The strict SVG reader: :func:`read_svg`, an SVG file or text into strokes, or an
:class:`SVGReadError` saying which file and why.

Why a hand parser beside svgelements (which is used here only for paint colours,
:func:`_color`): svgelements reads what it can and silently drops the rest. With
svgelements 1.9.6, a path stops at its first bad token (``M0 0 Q1 1``, ``M0 0 X 3 4``,
``L nan 1`` and a trailing comma each leave a bare move-to); a path that does not begin with
``M`` is kept; an out-of-range number (``1e999``) or an overflowing transform
(``scale(1e999)``) becomes infinite or NaN coordinates; an unknown transform (``skew(3)``)
and a malformed ``viewBox`` (``a b c d``) are ignored, and a zero-width one drops every
element; ``points`` with an odd or NaN number keep only the pairs before it; a negative
radius or stroke width passes and ``stroke-width="inf"`` becomes 0. Each of those gives a
drawing that is wrong without an error: strokes lost without a word, or NaN and infinite
coordinates that fail later, away from the file (:class:`StrokeSet` refuses them without
saying which file or element). This reader refuses all of them instead: malformed or
non-finite path data, transforms, ``viewBox``, lengths, ``points``, and negative sizes raise
:class:`SVGReadError`, a ``ValueError`` with the file name and the reason. It also parses the
XML safely (entity declarations and external entities refused; truncated XML is an error,
never a partial result), and reads Sketchify's own files exactly: the drawing group of
:func:`vectorize.to_svg` (``data-source-size``) gives the coordinates in source pixels.

Layout: :func:`read_svg` loads (:func:`_load`) and parses (:func:`_parse_xml`) the file, then
:func:`_read_tree` reads the tree in steps: the root's size (:func:`_root_size`), Sketchify's
drawing group (:func:`_find_drawing`), the elements with inherited paint (:func:`_walk`,
:func:`_paint`, :func:`_shape_strokes`) and the stroke set (:func:`_stroke_set`). The value
grammars (numbers, lengths, transforms, path data), the basic shapes and the curves as
quadratics are in :mod:`vectorize._svg_geometry`.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from ._strokes import StrokeSet
from ._svg_geometry import _Bad, _length, _mat, _numbers, _shape_subpaths, _to_quads, _transform

__all__ = ["read_svg", "SVGReadError"]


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


_SVG_NS = "http://www.w3.org/2000/svg"
_CONTAINERS = {"svg", "g", "a", "switch"}
_SHAPES = {"path", "line", "polyline", "polygon", "rect", "circle", "ellipse"}
_PAINT_PROPS = {"stroke", "fill", "stroke-width", "stroke-opacity", "opacity", "display"}
#: the paint of the root: SVG's defaults ("unset": no stroke given, black if nothing is filled)
_INITIAL_PAINT = {"stroke": "unset", "filled": False, "stroke-width": 1.0, "stroke-opacity": 1.0, "opacity": 1.0}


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


# --------------------------------------------------------------------------------------------
# the file and its XML
# --------------------------------------------------------------------------------------------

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


# --------------------------------------------------------------------------------------------
# paint
# --------------------------------------------------------------------------------------------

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
    """An opacity (a number or a percentage), clipped to [0, 1]."""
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


def _paint(st: dict, inh: dict, vb) -> dict:
    """An element's paint: the inherited paint ``inh`` with its own properties ``st`` (stroke
    colour, whether it is filled, stroke width in user units, stroke opacity, and opacity
    multiplied down the tree)."""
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
    return cur


# --------------------------------------------------------------------------------------------
# the tree
# --------------------------------------------------------------------------------------------

def _read_tree(root, tol):
    """The parsed ``<svg>`` root -> (strokes, {"width", "height"}), in the steps below."""
    vb, size = _root_size(root.attrib)
    drawing, draw_ctm, source_size = _find_drawing(root)
    if drawing is not None:  # to_svg's drawing group: its coordinates are source pixels
        size = source_size
        det = float(np.linalg.det(draw_ctm))
        if not (math.isfinite(det) and abs(det) > 1e-300):
            raise _Bad("the drawing group's transform is singular")
        base = np.linalg.inv(draw_ctm)
    else:
        base = _mat(1, 0, 0, 1, -vb[0], -vb[1]) if vb else np.eye(3)
    pieces = _walk(root, base, drawing, vb, tol)
    info = {"width": size[0] if size else None, "height": size[1] if size else None}
    if not pieces:
        return StrokeSet.empty(), info
    return _stroke_set(pieces), info


def _root_size(a: dict):
    """The root's ``viewBox`` (4 numbers, or None) and its size in pixels: the viewBox's, else
    ``width`` and ``height`` when both are given and not percentages (or None)."""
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
    return vb, size


def _svg_offset(el) -> np.ndarray:
    """The translation of a nested ``<svg>`` element's ``x`` and ``y``."""
    return _mat(1, 0, 0, 1, _length(el.get("x", "0"), "svg x"), _length(el.get("y", "0"), "svg y"))


def _find_drawing(root):
    """The drawing group of :func:`vectorize.to_svg` (the first ``<g>`` in document order with
    a valid ``data-source-size``, searched through containers only): (the group, its
    transform from the root, the source size), or (None, None, None)."""
    stack = [(root, np.eye(3))]
    while stack:
        el, ctm = stack.pop()
        loc, ok = _local(el.tag)
        if not ok or loc not in _CONTAINERS:
            continue
        if el is not root:
            ctm = ctm @ _transform(el.get("transform", ""))
            if loc == "svg":
                ctm = ctm @ _svg_offset(el)
        if loc == "g" and "data-source-size" in el.attrib:
            m = re.fullmatch(r"\s*(\d+)\s+(\d+)\s*", el.get("data-source-size"))
            if m and int(m.group(1)) > 0 and int(m.group(2)) > 0:
                return el, ctm, (int(m.group(1)), int(m.group(2)))
        stack.extend((c, ctm) for c in reversed(list(el)))
    return None, None, None


def _walk(root, base, drawing, vb, tol) -> list[tuple]:
    """Every stroked subpath in document order, as (quadratics (k, 3, 2), radius, opacity,
    RGB): containers and shapes of the SVG namespace, with transforms (from ``base``; the
    drawing group's children from its own source pixels) and paint inherited down the tree;
    ``display:none`` skips an element and all inside it."""
    pieces = []
    stack = [(root, base, dict(_INITIAL_PAINT))]
    while stack:
        el, ctm, inh = stack.pop()
        loc, ok = _local(el.tag)
        if not ok or (loc not in _CONTAINERS and loc not in _SHAPES):
            continue
        st = _style(el)
        if st.get("display", "").lower() == "none":
            continue
        cur = _paint(st, inh, vb)
        if el is drawing:
            ctm = np.eye(3)
        elif el is not root:
            ctm = ctm @ _transform(st.get("transform", el.get("transform", "")))
        if loc in _CONTAINERS:
            if loc == "svg" and el is not root:
                ctm = ctm @ _svg_offset(el)
            stack.extend((c, ctm, cur) for c in reversed(list(el)))
            continue
        pieces.extend(_shape_strokes(loc, st, vb, cur, ctm, tol))
    return pieces


def _shape_strokes(loc, st, vb, cur, ctm, tol) -> list[tuple]:
    """One shape's subpaths as (quadratics, radius, opacity, RGB), or none when it is not
    stroked: ``stroke="none"``, or only a fill (SVG's default stroke is none). With neither
    stroke nor fill it is a black stroke. The width scales with the transform's area."""
    subs = _shape_subpaths(loc, st, vb)
    if not subs or cur["stroke"] is None or (cur["stroke"] == "unset" and cur["filled"]):
        return []
    rgb, alpha = ((0.0, 0.0, 0.0), 1.0) if cur["stroke"] == "unset" else cur["stroke"]
    op = cur["stroke-opacity"] * cur["opacity"] * alpha
    scale = math.sqrt(abs(float(np.linalg.det(ctm[:2, :2]))))
    r = cur["stroke-width"] * scale / 2
    if not math.isfinite(r):
        raise _Bad("stroke width is not finite after the transform")
    return [(_to_quads(sub, ctm, tol), r, op, rgb) for sub in subs]


def _stroke_set(pieces) -> StrokeSet:
    """The subpaths as one float32 :class:`StrokeSet`, one chain (group) each; refuses
    coordinates or widths that float32 cannot hold."""
    ctrls, rads, ops, cols, groups = [], [], [], [], []
    for chain, (q, r, op, rgb) in enumerate(pieces):
        k = len(q)
        ctrls.append(q)
        rads.append(np.full((k, 2), r))
        ops.append(np.full((k, 2), op))
        cols.append(np.tile(rgb, (k, 1)))
        groups.append(np.full(k, chain, np.int64))
    ctrl = np.concatenate(ctrls)
    rad = np.concatenate(rads)
    lim = float(np.finfo(np.float32).max) / 4
    if not (np.all(np.abs(ctrl) < lim) and np.all(rad < lim)):
        raise _Bad("coordinates or stroke widths are not finite or too large")
    return StrokeSet(ctrl.astype(np.float32), rad.astype(np.float32), np.concatenate(ops).astype(np.float32),
                     np.concatenate(cols).astype(np.float32), np.concatenate(groups))
