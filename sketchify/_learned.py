"""The learned styles: Stage B v2 outlines (a pixel-difference edge network) drawn as whole
strokes, over the translator's learned pencil tone.

* outline: :class:`gan.EdgeDetector` (``gan/weights/edges.pt``, see its model card), optionally
  at several scales, drawn by :func:`filters.draw_lines` (thin, hysteresis, tangent gap linking,
  short pieces dropped, line weight from the network's confidence);
* tone (``tone_weight > 0``): the tone head that shares the outline network's encoder (a U-Net
  decoder in the same checkpoint, trained on CUFS artist sketches; one encoder pass gives both).
  ``model=PATH`` takes the tone from a v1 translator checkpoint instead
  (``gan/weights/learned.pt`` is the shipped one), and so does an outline checkpoint without a
  tone head (e.g. one straight from ``python -m gan.train_edges``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["learned_render", "prepare_learned", "MULTISCALE"]

#: the scales of ``multiscale="on"`` (the maps are averaged)
MULTISCALE = (0.5, 1.0, 1.5)


def _gan():
    try:
        import gan
        from gan import CheckpointError  # noqa: F401 - imports torch
    except ImportError as e:
        raise ValueError("the 'learned' styles need PyTorch, which is not installed: "
                         "pip install 'sketchify[torch]'") from e
    return gan


def prepare_learned(p: dict) -> None:
    """Load the networks once (cached per checkpoint), so a batch fails before any work."""
    gan = _gan()
    try:
        det = gan.cached_edge_detector(p.get("edges"))
        if p.get("tone_weight", 0) > 0 and (p.get("model") is not None or not det.has_tone):
            gan.cached_translator(p.get("model"))
    except gan.CheckpointError as e:
        raise ValueError(str(e)) from e


def learned_render(img, *, model, edges, line_low, line_high, gap, min_length, line_width,
                   multiscale, tone_weight, nms):
    """Ink (H, W) of the learned style for a float32 RGB photo in [0, 1]."""
    from filters import draw_lines

    gan = _gan()
    try:
        det = gan.cached_edge_detector(edges)
        scales = MULTISCALE if multiscale == "on" else (1.0,)
        if tone_weight > 0 and model is None and det.has_tone:
            prob, tone = det.sketch(img, scales=scales)  # one encoder pass for both
        else:
            prob = det(img, scales=scales)
            tone = gan.cached_translator(model)(img)["tone"] if tone_weight > 0 else None
    except gan.CheckpointError as e:
        raise ValueError(str(e)) from e
    lines = draw_lines(prob, low=line_low, high=line_high, gap=gap, min_length=min_length, width=line_width,
                       nms=nms)
    if tone is None:
        return lines
    return (1.0 - (1.0 - lines) * (1.0 - tone_weight * tone)).astype(np.float32)
