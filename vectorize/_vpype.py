"""Strokes as vpype geometry (vpype is an optional extra: ``pip install 'sketchify[plotter]'``)."""

from __future__ import annotations

import numpy as np

from ._strokes import StrokeSet

__all__ = ["to_line_collection", "to_vpype_document"]


def _vpype():
    try:
        import vpype
    except ImportError as e:
        raise ImportError("vpype interop needs vpype: pip install 'sketchify[plotter]' (or pip install vpype)") from e
    return vpype


def to_line_collection(strokes: StrokeSet, *, quantization: float = 0.5):
    """One vpype line (complex polyline, pixels = vpype's CSS px) per chain.

    Each quadratic is sampled so that no piece is longer than ``quantization`` px (straight
    quadratics, e.g. hatching, keep their two ends only).
    """
    vp = _vpype()
    from .bezier import evaluate

    if not (quantization > 0):
        raise ValueError(f"quantization must be > 0 px, got {quantization!r}")
    lc = vp.LineCollection()
    if not len(strokes):
        return lc
    seg_len = strokes.lengths(samples=8)
    straight = np.linalg.norm(strokes.control[:, 1] - strokes.control[:, [0, 2]].mean(1), axis=1) < 1e-3
    for c in strokes.chains():
        pts = [strokes.control[c[0], 0]]
        for i in c:
            k = 1 if straight[i] else max(1, int(np.ceil(seg_len[i] / quantization)))
            t = np.linspace(0, 1, k + 1, dtype=np.float32)[1:, None]
            pts.extend(evaluate(strokes.control[i][None], t)[:, 0])
        p = np.asarray(pts, np.float64)
        lc.append(p[:, 0] + 1j * p[:, 1])
    return lc


def to_vpype_document(strokes: StrokeSet, width: int, height: int, *, quantization: float = 0.5,
                      detail_length: float | None = None):
    """A vpype ``Document``: one layer per plotter layer (1 outlines, 2 detail, 3 hatching,
    :func:`vectorize.assign_layers`), named as in the SVG, page size = the image (px)."""
    vp = _vpype()
    from ._svg_write import DETAIL_FRACTION, LAYER_NAMES, assign_layers

    doc = vp.Document()
    dl = DETAIL_FRACTION * max(width, height) if detail_length is None else detail_length
    lay = assign_layers(strokes, detail_length=dl)
    for k in sorted(set(int(x) for x in lay)):
        lc = to_line_collection(strokes.subset(np.flatnonzero(lay == k)), quantization=quantization)
        if len(lc):
            doc.add(lc, k)
            doc.layers[k].set_property(vp.METADATA_FIELD_NAME, LAYER_NAMES.get(k, f"layer {k}"))
    doc.page_size = (float(width), float(height))
    return doc
