"""Plotter-ready SVG: one <path> per chain (M ... Q ...), byte-stable, with pen-travel ordering."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import numpy as np

from ._strokes import StrokeSet

__all__ = ["to_svg", "write_svg", "read_svg", "order_chains", "pen_travel", "PAPER_SIZES_MM"]

PAPER_SIZES_MM = {"a3": (297.0, 420.0), "a4": (210.0, 297.0), "a5": (148.0, 210.0),
                  "a6": (105.0, 148.0), "letter": (215.9, 279.4), "legal": (215.9, 355.6)}


def _chain_ends(s: StrokeSet):
    chains = s.chains()
    starts = np.array([s.control[c[0], 0] for c in chains]) if chains else np.zeros((0, 2))
    ends = np.array([s.control[c[-1], 2] for c in chains]) if chains else np.zeros((0, 2))
    return chains, starts, ends


def pen_travel(strokes: StrokeSet, order=None, reverse=None, start=(0.0, 0.0)) -> float:
    """Total pen-up distance (px) drawing the chains in ``order`` (default: as stored)."""
    chains, starts, ends = _chain_ends(strokes)
    if not chains:
        return 0.0
    order = np.arange(len(chains)) if order is None else np.asarray(order)
    rev = np.zeros(len(order), bool) if reverse is None else np.asarray(reverse, bool)
    down = np.where(rev[:, None], ends[order], starts[order])
    up = np.where(rev[:, None], starts[order], ends[order])
    prev = np.vstack([np.asarray(start, np.float64)[None], up[:-1]])
    return float(_dist(down, prev).sum())


def order_chains(strokes: StrokeSet, *, start=(0.0, 0.0), two_opt: bool = True) -> tuple[StrokeSet, dict]:
    """Reorder (and reverse) chains to shorten pen-up travel: greedy nearest end, then 2-opt.

    Returns:
        (reordered strokes, {"travel_before": px, "travel_after": px}).
    """
    chains, starts, ends = _chain_ends(strokes)
    before = pen_travel(strokes, start=start)
    if len(chains) < 2:
        return strokes, {"travel_before": before, "travel_after": before}
    n = len(chains)
    left = np.ones(n, bool)
    pos = np.asarray(start, np.float64)
    order, rev = [], []
    for _ in range(n):
        ds = np.linalg.norm(starts - pos, axis=1)
        de = np.linalg.norm(ends - pos, axis=1)
        ds[~left] = np.inf
        de[~left] = np.inf
        i_s, i_e = int(np.argmin(ds)), int(np.argmin(de))
        if ds[i_s] <= de[i_e]:
            order.append(i_s); rev.append(False); pos = ends[i_s]; left[i_s] = False
        else:
            order.append(i_e); rev.append(True); pos = starts[i_e]; left[i_e] = False
    if two_opt and n <= 2000:
        order, rev = _two_opt(order, rev, starts, ends, np.asarray(start, np.float64))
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
    out = StrokeSet(ctrl, rad, opa, strokes.color[perm], np.concatenate(grp), dict(strokes.meta))
    return out, {"travel_before": before, "travel_after": pen_travel(out, start=start)}


def _dist(a, b):
    d = np.asarray(a) - np.asarray(b)
    return np.hypot(d[..., 0], d[..., 1])


def _two_opt(order, rev, starts, ends, start, max_rounds=3, window: int = 60):
    """2-opt on the sequence of chains: reverse a run (and each chain in it) if travel drops.

    For each position i, every run i..j with j < i + ``window`` is scored at once (numpy) and
    the best improving reversal is applied.
    """
    order = np.asarray(order)
    rev = np.asarray(rev, bool)
    A = np.where(rev[:, None], ends[order], starts[order])  # pen down at position k
    B = np.where(rev[:, None], starts[order], ends[order])  # pen up at position k
    n = len(order)
    for _ in range(max_rounds):
        improved = False
        for i in range(n - 1):
            prev = start if i == 0 else B[i - 1]
            j = np.arange(i + 1, min(n, i + window))
            has_next = j + 1 < n
            nxt = A[np.minimum(j + 1, n - 1)]
            old = _dist(A[i], prev) + np.where(has_next, _dist(nxt, B[j]), 0)
            new = _dist(B[j], prev) + np.where(has_next, _dist(nxt, A[i]), 0)
            gain = old - new
            k = int(np.argmax(gain))
            if gain[k] > 1e-9:
                jj = int(j[k])
                sl = slice(i, jj + 1)
                order[sl] = order[sl][::-1]
                rev[sl] = ~rev[sl][::-1]
                A[sl], B[sl] = B[sl][::-1].copy(), A[sl][::-1].copy()
                improved = True
        if not improved:
            break
    return order.tolist(), rev.tolist()


def _fmt(v: float, precision: int) -> str:
    s = f"{v:.{precision}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _hex(rgb) -> str:
    r, g, b = (int(round(float(np.clip(c, 0, 1)) * 255)) for c in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def to_svg(strokes: StrokeSet, width: int, height: int, *, paper: str | None = None,
           paper_size_mm=None, margin_mm: float = 10.0, precision: int = 2,
           layers=None, stroke_width: float | None = None, order: bool = True,
           title: str = "sketchify") -> tuple[str, dict]:
    """SVG text for a stroke set (and a report with the pen travel before/after ordering).

    One ``<path>`` per chain with ``M x y Q x1 y1 x2 y2 ...`` commands; the stroke width is
    twice the chain's mean radius (or ``stroke_width`` px for all); round caps and joins.
    The ``viewBox`` is in source pixels; ``paper`` (``a4``, ``a3``, ``letter``, ...) or
    ``paper_size_mm=(w, h)`` sets a physical size in millimetres and fits the drawing inside
    the margins, centred and aspect-preserving (portrait or landscape, whichever fits better).
    Numbers have fixed ``precision``; no timestamps: the same input gives the same bytes.

    Args:
        layers: optional (N,) int layer of each stroke; each layer becomes an Inkscape layer
            (``<g inkscape:groupmode="layer">``). Default: one layer.
    """
    if not isinstance(width, (int, np.integer)) or not isinstance(height, (int, np.integer)) or width < 1 or height < 1:
        raise ValueError(f"width and height must be positive integers, got {width!r}, {height!r}")
    if not isinstance(precision, int) or not 0 <= precision <= 6:
        raise ValueError(f"precision must be an integer in [0, 6], got {precision!r}")
    report = {"travel_before": 0.0, "travel_after": 0.0}
    if order and len(strokes):
        strokes, report = order_chains(strokes)
    if layers is None:
        layers = np.zeros(len(strokes), np.int64)
    layers = np.asarray(layers)
    if layers.shape != (len(strokes),):
        raise ValueError(f"layers must have shape ({len(strokes)},), got {layers.shape}")
    size_attr = f'width="{width}" height="{height}"'
    transform = ""
    if paper is not None or paper_size_mm is not None:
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
    else:
        view = f"0 0 {width} {height}"
    f = lambda v: _fmt(v, precision)  # noqa: E731
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" '
           f'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           f'{size_attr} viewBox="{view}">',
           f"<title>{title}</title>",
           f'<g id="drawing" data-source-size="{width} {height}" fill="none" '
           f'stroke-linecap="round" stroke-linejoin="round"{transform}>']
    chains = strokes.chains()
    by_layer: dict[int, list] = {}
    for c in chains:
        by_layer.setdefault(int(layers[c[0]]), []).append(c)
    for lay in sorted(by_layer):
        out.append(f'<g inkscape:groupmode="layer" inkscape:label="layer {lay}" id="layer{lay}">')
        for c in by_layer[lay]:
            ctrl = strokes.control[c]
            d = [f"M{f(ctrl[0, 0, 0])} {f(ctrl[0, 0, 1])}"]
            for seg in ctrl:
                d.append(f"Q{f(seg[1, 0])} {f(seg[1, 1])} {f(seg[2, 0])} {f(seg[2, 1])}")
            sw = stroke_width if stroke_width is not None else 2.0 * float(strokes.radius[c].mean())
            col = _hex(strokes.color[c[0]])
            op = float(strokes.opacity[c].mean())
            extra = f' stroke-opacity="{_fmt(op, 3)}"' if op < 0.999 else ""
            out.append(f'<path d="{" ".join(d)}" stroke="{col}" stroke-width="{_fmt(sw, 3)}"{extra}/>')
        out.append("</g>")
    out.append("</g>")
    out.append("</svg>")
    report.update(paths=len(chains), segments=len(strokes))
    return "\n".join(out) + "\n", report


def write_svg(path, strokes: StrokeSet, width: int, height: int, **kw) -> dict:
    """Write :func:`to_svg` output atomically; returns its report plus ``bytes``."""
    text, rep = to_svg(strokes, width, height, **kw)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        old = os.umask(0)
        os.umask(old)
        os.chmod(tmp, 0o666 & ~old)
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    rep["bytes"] = len(text.encode("utf-8"))
    return rep


_NUM = r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def read_svg(path_or_text) -> tuple[StrokeSet, dict]:
    """Read an SVG written by :func:`to_svg` back into strokes (in source pixels).

    Supports ``M`` / ``Q`` path data (absolute), stroke width and colour, and the drawing
    transform of a paper size. Returns (strokes, {"width", "height"}).
    """
    text = str(path_or_text)
    if not text.lstrip().startswith("<"):
        text = Path(path_or_text).read_text(encoding="utf-8")
    # path data are in source pixels (a paper size only adds a transform on the group)
    src = re.search(r'data-source-size="(\d+) (\d+)"', text)
    vb = re.search(r'viewBox="0 0 (' + _NUM + r") (" + _NUM + r')"', text)
    if src:
        wh = (int(src.group(1)), int(src.group(2)))
    else:
        wh = (int(round(float(vb.group(1)))), int(round(float(vb.group(2))))) if vb else None
    ctrls, rads, cols, ops, groups = [], [], [], [], []
    for g, m in enumerate(re.finditer(r"<path ([^>]*)/>", text)):
        attrs = m.group(1)
        d = re.search(r'd="([^"]*)"', attrs).group(1)
        sw = float(re.search(r'stroke-width="(' + _NUM + ')"', attrs).group(1))
        col = re.search(r'stroke="#([0-9a-fA-F]{6})"', attrs)
        rgb = [int(col.group(1)[i : i + 2], 16) / 255 for i in (0, 2, 4)] if col else [0, 0, 0]
        opm = re.search(r'stroke-opacity="(' + _NUM + ')"', attrs)
        op = float(opm.group(1)) if opm else 1.0
        toks = re.findall(r"[MQ]|" + _NUM, d)
        cur = None
        i = 0
        while i < len(toks):
            t = toks[i]
            if t == "M":
                cur = np.array([float(toks[i + 1]), float(toks[i + 2])])
                i += 3
            elif t == "Q":
                p1 = np.array([float(toks[i + 1]), float(toks[i + 2])])
                p2 = np.array([float(toks[i + 3]), float(toks[i + 4])])
                ctrls.append(np.stack([cur, p1, p2]))
                rads.append([sw / 2, sw / 2])
                cols.append(rgb)
                ops.append([op, op])
                groups.append(g)
                cur = p2
                i += 5
            else:
                raise ValueError(f"unsupported path data near {t!r}; read_svg reads Sketchify's own SVG")
    if not ctrls:
        return StrokeSet.empty(), {"width": wh[0] if wh else None, "height": wh[1] if wh else None}
    ctrl = np.asarray(ctrls, np.float32)
    rad = np.asarray(rads, np.float32)
    return (StrokeSet(ctrl, rad, np.asarray(ops, np.float32), np.asarray(cols, np.float32),
                      np.asarray(groups)),
            {"width": wh[0] if wh else None, "height": wh[1] if wh else None})
