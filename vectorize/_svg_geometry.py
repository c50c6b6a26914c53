"""The strict SVG reader's grammars and geometry (:mod:`vectorize._svg_read` walks the document).

* Values, strictly: numbers (:func:`_numbers`), lengths with CSS units (:func:`_length`),
  transform lists (:func:`_transform`), path data (:func:`_parse_d`, the SVG 1.1 grammar,
  with a cursor :class:`_PathData`). Anything malformed or not finite raises :class:`_Bad`
  with what and where; nothing is skipped.
* Elements as segments: :func:`_shape_subpaths` gives a ``<path>``, ``<line>``,
  ``<polyline>``, ``<polygon>``, ``<circle>``, ``<ellipse>`` or ``<rect>`` as subpaths of
  absolute segments ``("L", p0, p1)``, ``("Q", p0, p1, p2)``, ``("C", p0, p1, p2, p3)`` and
  ``("E", centre, rx, ry, phi, theta1, dtheta, p0, p1)`` (elliptical arcs, :func:`_arc_center`).
* Segments as quadratics: :func:`_to_quads` maps a subpath through a transform into
  quadratic Béziers, lines exactly, cubics (:func:`_cubic_quads`) and arcs
  (:func:`_arc_quads`) within a tolerance.
"""

from __future__ import annotations

import math
import re

import numpy as np


class _Bad(Exception):
    """Internal: a malformed value; turned into :class:`SVGReadError` with the source name."""


_NUM = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NUM_RE = re.compile(_NUM)
_WSP_RE = re.compile(r"[ \t\r\n\f]*")
_SEP_RE = re.compile(r"[ \t\r\n\f]*,?[ \t\r\n\f]*")
_CMD_RE = re.compile(r"[MmLlHhVvCcSsQqTtAaZz]")
_FLAG_RE = re.compile(r"[01]")
_LEN_RE = re.compile(r"\s*(" + _NUM + r")\s*(px|mm|cm|in|pt|pc|em|ex|%)?\s*\Z", re.I)
_UNITS = {"": 1.0, "px": 1.0, "mm": 96 / 25.4, "cm": 96 / 2.54, "in": 96.0, "pt": 96 / 72,
          "pc": 16.0, "em": 16.0, "ex": 8.0}
#: numbers each path command takes
_ARGS = {"m": 2, "l": 2, "h": 1, "v": 1, "c": 6, "s": 4, "q": 4, "t": 2, "a": 7}
_MAX_SUB = 256  # most quadratics one cubic or arc becomes


# --------------------------------------------------------------------------------------------
# numbers, lengths, transforms
# --------------------------------------------------------------------------------------------

def _finite(v: float, what: str) -> float:
    """``v``, or :class:`_Bad` when it is NaN or infinite."""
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
    """The SVG matrix(a b c d e f) as a 3x3 matrix acting on columns (x, y, 1)."""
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


# --------------------------------------------------------------------------------------------
# path data
# --------------------------------------------------------------------------------------------

def _parse_d(d: str) -> list[list[tuple]]:
    """Path data -> subpaths, each a list of absolute segments (strict SVG 1.1 grammar).

    Segments: ``("L", p0, p1)``, ``("Q", p0, p1, p2)``, ``("C", p0, p1, p2, p3)`` and
    ``("E", centre, rx, ry, phi, theta1, dtheta, p0, p1)`` for elliptical arcs. A command
    letter takes one or more sets of numbers; after the first set of an ``M`` / ``m`` the
    sets are line-tos. Empty subpaths (a lone ``M``) are dropped.
    """
    p = _PathData(d)
    while p.i < p.n:
        lc, rel = p.command()
        if lc == "z":
            p.close()
            continue
        args = p.arguments(lc)
        if lc == "m":
            p.move(args, rel)
        else:
            p.draw(lc, rel, args)
        while p.another_set():
            p.draw("l" if lc == "m" else lc, rel, p.arguments(lc))
    return [s for s in p.subs if s]


class _PathData:
    """A cursor over one ``d`` attribute (``i``, the next character) and what has been read:
    the subpaths, the current point, the subpath's start and the last control point."""

    def __init__(self, d: str):
        self.d, self.n = d, len(d)
        self.i = _WSP_RE.match(d).end()
        self.subs: list[list[tuple]] = []
        self.cur = self.start = None
        self.prev = None  # (command letter, last control point) for S / T reflection
        self.need_sub = False  # after Z: the next segment begins a new subpath

    def error(self, pos: int, what: str) -> _Bad:
        """A :class:`_Bad` saying where (character ``pos``, the text near it) and what."""
        d, n = self.d, self.n
        near = f"near {d[pos:pos + 16]!r}" if pos < n else "at the end"
        return _Bad(f"malformed path data {d[:40]!r}{'...' if n > 40 else ''} at character {pos} {near}: {what}")

    def number(self, pos: int, flag: bool = False) -> tuple[float, int]:
        """The number (or arc flag, 0 or 1) at ``pos`` and the position after it."""
        m = (_FLAG_RE if flag else _NUM_RE).match(self.d, pos)
        if not m:
            raise self.error(pos, "expected a flag (0 or 1)" if flag else "expected a number")
        v = float(m.group())
        if not math.isfinite(v):
            raise self.error(pos, "number out of range")
        return v, m.end()

    def command(self) -> tuple[str, bool]:
        """The next command letter, lower case, and whether it is relative; the first must be
        a move-to. Moves past the letter and the whitespace after it."""
        m = _CMD_RE.match(self.d, self.i)
        if not m:
            raise self.error(self.i, "expected a command letter")
        cmd = m.group()
        if self.cur is None and cmd.lower() != "m":
            raise self.error(self.i, "path data must begin with M or m")
        self.i = _WSP_RE.match(self.d, m.end()).end()
        return cmd.lower(), cmd.islower()

    def arguments(self, lc: str) -> list[float]:
        """One set of numbers for command ``lc`` (the arc's 4th and 5th are flags)."""
        args = []
        for a in range(_ARGS[lc]):
            if a:
                self.i = _SEP_RE.match(self.d, self.i).end()
            v, self.i = self.number(self.i, flag=(lc == "a" and a in (3, 4)))
            args.append(v)
        return args

    def another_set(self) -> bool:
        """Whether another set of numbers follows for the same command; moves past the separator.
        A comma not followed by a number raises."""
        j = _SEP_RE.match(self.d, self.i).end()
        if j < self.n and (self.d[j].isdigit() or self.d[j] in "+-."):
            self.i = j
            return True
        if "," in self.d[self.i:j]:
            raise self.error(self.i, "a comma must be followed by a number")
        self.i = j
        return False

    def close(self) -> None:
        """``Z``: a line back to the subpath's start unless there already; the next segment
        begins a new subpath there."""
        if self.subs and self.subs[-1] and self.cur != self.start:
            self.subs[-1].append(("L", self.cur, self.start))
        self.cur, self.prev, self.need_sub = self.start, None, True

    def move(self, args: list[float], rel: bool) -> None:
        """``M`` / ``m`` (its first set of numbers): a new subpath."""
        ox, oy = self.cur if (rel and self.cur is not None) else (0.0, 0.0)
        self.cur = self.start = (args[0] + ox, args[1] + oy)
        self.subs.append([])
        self.prev, self.need_sub = None, False

    def draw(self, lc: str, rel: bool, args: list[float]) -> None:
        """One drawing command (``l h v c s q t a``) with one set of numbers."""
        if self.need_sub:
            self.subs.append([])
            self.need_sub = False
        seg, self.cur, self.prev = _segment(lc, rel, args, self.cur, self.prev)
        if seg is not None:
            self.subs[-1].append(seg)


def _segment(lc: str, rel: bool, args: list[float], cur, prev):
    """One drawing command from the current point ``cur``: (the absolute segment, or None for
    an arc to its own start; the new current point; the control point that ``S`` / ``T``
    reflect next, or None)."""
    ox, oy = cur if (rel and cur is not None) else (0.0, 0.0)
    pts = [(args[j] + ox, args[j + 1] + oy) for j in range(0, len(args) - 1, 2)]
    if lc == "l":
        return ("L", cur, pts[0]), pts[0], None
    if lc == "h":
        nxt = (args[0] + ox, cur[1])
        return ("L", cur, nxt), nxt, None
    if lc == "v":
        nxt = (cur[0], args[0] + (cur[1] if rel else 0.0))
        return ("L", cur, nxt), nxt, None
    if lc == "c":
        return ("C", cur, pts[0], pts[1], pts[2]), pts[2], ("c", pts[1])
    if lc == "s":
        c1 = (2 * cur[0] - prev[1][0], 2 * cur[1] - prev[1][1]) if prev and prev[0] == "c" else cur
        return ("C", cur, c1, pts[0], pts[1]), pts[1], ("c", pts[0])
    if lc == "q":
        return ("Q", cur, pts[0], pts[1]), pts[1], ("q", pts[0])
    if lc == "t":
        c1 = (2 * cur[0] - prev[1][0], 2 * cur[1] - prev[1][1]) if prev and prev[0] == "q" else cur
        return ("Q", cur, c1, pts[0]), pts[0], ("q", c1)
    nxt = (args[5] + ox, args[6] + oy)  # arc
    seg = _arc_center(cur, args[0], args[1], args[2], args[3], args[4], nxt) if nxt != cur else None
    return seg, nxt, None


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


# --------------------------------------------------------------------------------------------
# basic shapes
# --------------------------------------------------------------------------------------------

def _shape_subpaths(tag, a, vb) -> list[list[tuple]]:
    """Geometry of one basic shape or path element (attributes ``a``, the root's viewBox
    ``vb`` for percentages) as subpaths of absolute segments."""
    vw, vh = (vb[2], vb[3]) if vb else (None, None)
    if tag == "path":
        if "d" not in a:
            raise _Bad("a <path> has no d attribute")
        return _parse_d(a["d"])
    if tag == "line":
        L = lambda k, ref: _attr_length(a, tag, k, ref)  # noqa: E731
        return [[("L", (L("x1", vw), L("y1", vh)), (L("x2", vw), L("y2", vh)))]]
    if tag in ("polyline", "polygon"):
        return _poly_subpaths(tag, a)
    if tag in ("circle", "ellipse"):
        diag = math.hypot(vw, vh) / math.sqrt(2) if vb else None
        return _ellipse_subpaths(tag, a, vw, vh, diag)
    return _rect_subpaths(a, vw, vh)


def _attr_length(a, tag, k, ref):
    """Attribute ``k`` of a ``<tag>`` as a length (default 0), ``%`` of ``ref``."""
    return _length(a.get(k, "0"), f"{tag} {k}", ref)


def _poly_subpaths(tag, a) -> list[list[tuple]]:
    """``<polyline>`` / ``<polygon>`` (closed back to its first point): one subpath of lines."""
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


def _ellipse_subpaths(tag, a, vw, vh, diag) -> list[list[tuple]]:
    """``<circle>`` / ``<ellipse>`` (``rx`` / ``ry`` ``auto`` take the other): one full arc
    from its rightmost point, or nothing for a zero radius."""
    L = lambda k, ref: _attr_length(a, tag, k, ref)  # noqa: E731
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


def _rect_subpaths(a, vw, vh) -> list[list[tuple]]:
    """``<rect>``: four lines, or with rounded corners (``rx`` / ``ry``, one taking the other,
    at most half the side) lines and quarter arcs clockwise from the top edge."""
    L = lambda k, ref: _attr_length(a, "rect", k, ref)  # noqa: E731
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


# --------------------------------------------------------------------------------------------
# segments as quadratics
# --------------------------------------------------------------------------------------------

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
