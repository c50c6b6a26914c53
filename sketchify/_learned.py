"""The learned styles: Stage B v2 outlines (a pixel-difference edge network) and, inside the
faces found, the line head's artists' lines, drawn as whole pen strokes, over the learned
pencil tone; every head comes from one encoder pass (:func:`gan.predict_heads`).

* outline: the outline network (``gan/weights/edges.pt``, see its model card) on ONNX Runtime
  (its shipped export, :class:`gan.OnnxEdgeDetector`) or PyTorch (:class:`gan.EdgeDetector`),
  as :func:`gan.cached_runtime` picks; optionally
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

__all__ = ["learned_render", "learned_parts", "prepare_learned", "MULTISCALE", "FACE_WIDTH", "DETAIL_SIGMA"]

#: the scales of ``multiscale="on"`` (the maps are averaged)
MULTISCALE = (0.5, 1.0, 1.5)


def _translator(model):
    """The v1 translator (PyTorch only), a ValueError saying so where torch is missing."""
    import gan

    try:
        import torch  # noqa: F401 - the v1 translator has no ONNX export
    except ImportError as e:
        raise ValueError("the 'learned' styles' v1 translator (the 'model' parameter, or a tone from an "
                         "outline checkpoint without a tone head) needs PyTorch, which is not installed: "
                         "pip install 'sketchify[torch]'") from e
    return gan.cached_translator(model)


def prepare_learned(p: dict) -> None:
    """Load the networks once (cached per checkpoint), so a batch fails before any work. The
    outline network runs on ONNX Runtime or PyTorch (:func:`gan.cached_runtime`)."""
    import gan

    try:
        det = gan.cached_runtime(p.get("edges"))
        if p.get("tone_weight", 0) > 0 and (p.get("model") is not None or not det.has_tone):
            _translator(p.get("model"))
    except gan.CheckpointError as e:
        raise ValueError(str(e)) from e


#: the blur (a fraction of the photo's shorter side) under which ``photo_detail`` takes the
#: photo's own detail: 8 px on the 200 x 250 CUFS faces
DETAIL_SIGMA = 0.04


def _with_detail(tone, img, amount: float):
    """The learned tone plus ``amount`` x the photo's detail layer (its grey, blurred by
    :data:`DETAIL_SIGMA` of the shorter side, minus itself: darker than its surroundings is
    more ink). The tone head is smooth; the detail gives back the hair, the eyes, the glasses."""
    if amount <= 0:
        return tone
    import cv2
    from sketchcore.checks import as_gray

    g = as_gray(img).astype(np.float32)
    sigma = max(0.5, DETAIL_SIGMA * min(g.shape))
    return np.clip(tone + amount * (cv2.GaussianBlur(g, (0, 0), sigma) - g), 0, 1).astype(np.float32)


#: the face box width (px) at which the face regions are drawn (``faces="auto"``, the style
#: parameter ``face_width``): the line head was trained on faces 40-400 px wide; smaller faces
#: are enlarged to about this width. 200 draws faces a little better (held-apart edge F +0.005
#: on average, CUFS training cells all higher) but costs 20% of the time and 0.003 of BSDS
#: drawing F; the default stays 160 (docs/experiments/2026-12-19-portraits.md)
FACE_WIDTH = 160.0


def _strength(det, img, lines: str, scales, want_tone: bool):
    """(line strength map, tone or None) of the photo from one encoder pass per scale."""
    want = ["boundary" if lines in ("boundary", "auto") or not det.has_lines else "lines"]
    if lines == "both" and det.has_lines:
        want.append("lines")
    if want_tone:
        want.append("tone")
    maps = det.heads(img, scales=scales, want=want)
    parts = [maps[k] for k in ("boundary", "lines") if k in maps]
    prob = parts[0] if len(parts) == 1 else np.maximum(*parts)
    return prob, maps.get("tone")


def _face_regions(img, boxes, factor: float = 1.8):
    """(y0, y1, x0, x1) of each face box grown by ``factor`` (hair, chin, ears), in the photo."""
    h, w = img.shape[:2]
    out = []
    for x, y, bw, bh in boxes:
        cx, cy, half = x + bw / 2, y + bh * 0.55, factor * max(bw, bh) / 2
        y0, y1 = int(max(0, cy - 1.15 * half)), int(min(h, cy + 1.05 * half))
        x0, x1 = int(max(0, cx - half)), int(min(w, cx + half))
        if y1 - y0 >= 8 and x1 - x0 >= 8:
            out.append((y0, y1, x0, x1, float(bw)))
    return out


def _draw(prob, *, line_low, line_high, gap, min_length, line_width, nms, render, scale=1.0):
    from filters import draw_lines

    return draw_lines(prob, low=line_low, high=line_high, gap=gap * scale, min_length=min_length * scale,
                      width=line_width * scale, nms=nms, render=render, taper=6.0 * scale)


def _faces_drawn(det, img, ink, lines, draw_args, face_width=FACE_WIDTH):
    """Redraw every face smaller than ``face_width`` at the scale where the network sees its
    features: the region enlarged, its lines found and drawn there (strokes ``scale`` times
    wider), scaled back (area averaging: fine, anti-aliased strokes) and blended into ``ink``
    under a feathered ellipse."""
    import cv2
    from filters import find_faces

    boxes = find_faces(img)
    same = lines in ("artist", "both") or not det.has_lines  # the base drawing has the face's lines
    for y0, y1, x0, x1, bw in _face_regions(img, boxes):
        s = float(min(4.0, max(1.0, face_width / max(bw, 1.0))))
        if same and s <= 1.25:
            continue  # big enough already
        crop = img[y0:y1, x0:x1]
        hh, ww = crop.shape[:2]
        up = crop if s == 1 else cv2.resize(crop, (round(ww * s), round(hh * s)), interpolation=cv2.INTER_CUBIC)
        prob, _ = _strength(det, np.clip(up, 0, 1), "artist" if det.has_lines else "boundary", (1.0,), False)
        face = _draw(prob, scale=s, **draw_args)
        if s != 1:
            face = cv2.resize(face, (ww, hh), interpolation=cv2.INTER_AREA)
        yy, xx = np.mgrid[0:hh, 0:ww].astype(np.float32)
        r = np.hypot((yy + 0.5 - hh / 2) / (hh / 2), (xx + 0.5 - ww / 2) / (ww / 2))
        m = np.clip((1.0 - r) / 0.25, 0, 1)  # 1 inside, feathered over the outer quarter
        ink[y0:y1, x0:x1] = (1 - m) * ink[y0:y1, x0:x1] + m * face
    return ink


def learned_parts(img, *, model, edges, line_low, line_high, gap, min_length, line_width,
                  multiscale, tone_weight, nms, lines="boundary", faces="off", render="disc",
                  texture="flat", face_low=None, face_high=None, line_weight=1.0, photo_detail=0.0,
                  texture_strength=1.0, face_width=FACE_WIDTH):
    """(line ink, tone ink or None), each (H, W) float32 in [0, 1], of the learned styles: the
    parts that :func:`learned_render` composes and that the vector output traces and hatches
    (so raster and SVG use the same tone). The tone is the network's tone head (the same
    encoder pass as the lines) unless ``model`` names a v1 translator or the outline checkpoint
    has no tone head; None when ``tone_weight`` is 0, plus ``photo_detail`` x the photo's own
    detail layer. The tone is flat (``texture`` is applied by :func:`learned_render`, on the
    raster only), the lines at full ink (``line_weight`` is applied by the composition). See
    :func:`learned_render`."""
    import gan

    draw_args = dict(line_low=line_low, line_high=line_high, gap=gap, min_length=min_length,
                     line_width=line_width, nms=nms, render=render)
    try:
        det = gan.cached_runtime(edges)
        scales = MULTISCALE if multiscale == "on" else (1.0,)
        own_tone = tone_weight > 0 and model is None and det.has_tone
        prob, tone = _strength(det, img, lines, scales, own_tone)  # one encoder pass for all heads
        if tone_weight > 0 and not own_tone:
            tone = _translator(model)(img)["tone"]
        ink = _draw(prob, **draw_args)
        if faces == "auto":  # the faces' own hysteresis (the line head's map is calibrated apart)
            fa = {**draw_args, "line_low": line_low if face_low is None else face_low,
                  "line_high": line_high if face_high is None else face_high}
            ink = _faces_drawn(det, img, ink, lines, fa, face_width)
    except gan.CheckpointError as e:
        raise ValueError(str(e)) from e
    tone = None if tone is None or tone_weight <= 0 else np.clip(np.asarray(tone, np.float32), 0, 1)
    if tone is not None:
        tone = _with_detail(tone, img, photo_detail)
    return np.clip(ink, 0, 1).astype(np.float32), tone


def learned_render(img, *, tone_weight, texture="flat", line_weight=1.0, texture_strength=1.0, **params):
    """Ink (H, W) of the learned style for a float32 RGB photo in [0, 1]: ``line_weight`` x the
    lines over ``tone_weight`` x the tone,
    ``1 - (1 - line_weight * lines) (1 - tone_weight * tone)``.

    ``lines``: which map is drawn: ``"artist"`` (the line head trained on artists' sketches; the
    boundary head where the checkpoint has no line head), ``"boundary"`` (the BSDS500 object
    outlines), ``"both"`` (their maximum) or ``"auto"`` (the boundary head, and the artist's
    lines inside the faces that ``faces="auto"`` finds: scenes keep the outlines that BSDS500
    annotators draw, faces get the features that artists draw). ``faces="auto"`` redraws the
    faces found by :func:`filters.find_faces` with the line head, at the scale where their
    features survive (enlarged to about ``face_width`` px, default :data:`FACE_WIDTH`), with the hysteresis thresholds
    ``face_low`` / ``face_high`` (chosen on the CUFS training pairs) instead of ``line_low`` /
    ``line_high``. ``render``: ``"pen"``
    (anti-aliased, weighted, tapered strokes) or ``"disc"``. ``texture="graphite"`` draws the
    tone as pencil strokes on paper grain (:func:`filters.graphite`, Lu et al. 2012's texture
    rendering, seeded: the same photo gives the same drawing), mixed ``texture_strength`` :
    ``1 - texture_strength`` with the smooth tone; ``"flat"`` as a smooth grey. ``photo_detail``
    adds the photo's own detail layer to the learned tone (:data:`DETAIL_SIGMA`)."""
    ink, tone = learned_parts(img, tone_weight=tone_weight, **params)
    ink = line_weight * ink
    if tone is None:
        return ink.astype(np.float32)
    if texture == "graphite" and texture_strength > 0:
        from filters import graphite

        tone = (1.0 - texture_strength) * tone + texture_strength * graphite(tone)
    return (1.0 - (1.0 - ink) * (1.0 - tone_weight * tone)).astype(np.float32)
