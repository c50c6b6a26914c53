"""Portraits: the learned style keeps a face's features, draws them like a pen, and learned-pencil's
raster and SVG share one tone (the shipped networks; no training here)."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import sketchify  # noqa: E402
from test_cli import run  # noqa: E402


def synthetic_face(size: int) -> np.ndarray:
    """An oval face (``size`` px wide) with two dark eyes, brows and a mouth on a grey ground."""
    import cv2

    h, w = int(round(size * 1.4)), size
    img = np.full((h, w, 3), (0.55, 0.6, 0.65), np.float32)
    s = size / 100.0
    cv2.ellipse(img, (int(50 * s), int(70 * s)), (int(38 * s), int(50 * s)), 0, 0, 360, (0.93, 0.8, 0.7), -1,
                cv2.LINE_AA)
    for ex in (33, 67):
        cv2.ellipse(img, (int(ex * s), int(60 * s)), (max(1, int(7 * s)), max(1, int(4 * s))), 0, 0, 360,
                    (0.1, 0.08, 0.08), -1, cv2.LINE_AA)
        cv2.line(img, (int((ex - 9) * s), int(49 * s)), (int((ex + 9) * s), int(48 * s)), (0.2, 0.15, 0.1),
                 max(1, int(3 * s)), cv2.LINE_AA)
    cv2.ellipse(img, (int(50 * s), int(95 * s)), (max(1, int(13 * s)), max(1, int(4 * s))), 0, 0, 360,
                (0.55, 0.15, 0.15), -1, cv2.LINE_AA)
    return np.clip(img, 0, 1)


def _window(ink, cx, cy, half, s):
    y0, y1 = int((cy - half) * s), int(np.ceil((cy + half) * s)) + 1
    x0, x1 = int((cx - half) * s), int(np.ceil((cx + half) * s)) + 1
    return ink[max(0, y0):y1, max(0, x0):x1]


@pytest.mark.parametrize("size", [60, 300])
def test_learned_draws_the_eyes_and_the_mouth(size):
    img = synthetic_face(size)
    ink = sketchify.sketch(img, style="learned").ink
    s = size / 100.0
    for name, (cx, cy) in {"left eye": (33, 60), "right eye": (67, 60), "mouth": (50, 95)}.items():
        win = _window(ink, cx, cy, 10, s)
        assert win.max() > 0.5, f"no stroke at the {name} of a {size} px face"
    # and not everywhere: the cheek between eye and mouth stays mostly paper
    assert _window(ink, 30, 80, 3, s).mean() < 0.35


def test_learned_lines_are_anti_aliased():
    ink = sketchify.sketch(synthetic_face(300), style="learned").ink
    drawn = ink[ink > 0.02]
    grey = ((drawn > 0.1) & (drawn < 0.9)).mean()
    assert grey > 0.15, "strokes have no grey edge pixels: aliased"


def test_learned_pencil_raster_and_svg_share_the_tone():
    from sketchify._learned import learned_parts
    from sketchify._styles import get_style
    from sketchify._vector import _style_parts

    img = synthetic_face(120)
    params = {**get_style("learned-pencil").params, "texture": "flat"}
    ink_svg, lines, tone_svg = _style_parts(img, "learned-pencil", params)
    raster = sketchify.sketch(img, style="learned-pencil", texture="flat").ink
    np.testing.assert_allclose(ink_svg, raster, atol=1e-6)
    _, tone = learned_parts(img, **params)
    np.testing.assert_allclose(tone_svg, params["tone_weight"] * tone, atol=1e-6)


def test_learned_on_tiny_and_thin_photos_with_faces_on():
    for shape in [(1, 1, 3), (1, 300, 3), (300, 1, 3), (7, 9, 3)]:
        ink = sketchify.sketch(np.full(shape, 0.5, np.float32), style="learned", faces="auto").ink
        assert ink.shape == shape[:2] and np.isfinite(ink).all()


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_set_min_length_reaches_the_style(tmp_path, suffix):
    from PIL import Image

    p = tmp_path / "face.png"
    Image.fromarray((synthetic_face(120) * 255).astype(np.uint8)).save(p)
    out = tmp_path / f"out.{suffix}"
    r = run(str(p), "-o", str(out), "--style", "learned", "--set", "min_length=5")
    assert r.returncode == 0, r.stderr
    assert out.exists() and out.stat().st_size > 0


def test_web_svg_sends_style_parameters_apart_from_the_tracer(monkeypatch):
    from sketchify.web import _server

    seen = {}

    class Stop(Exception):
        pass

    def fake_vectorize(img, **kw):
        seen.update(kw)
        raise Stop

    class Job:
        def report(self, *a, **k):
            pass

    class Photo:
        image = synthetic_face(40)

    monkeypatch.setattr(_server.sketchify, "vectorize", fake_vectorize)
    with pytest.raises(Stop):
        _server.svg_work(Job(), Photo(), sketchify.get_style("learned"), {"min_length": 5.0}, "medium")
    assert seen["params"] == {"min_length": 5.0} and "min_length" not in seen


def test_learned_pencil_line_weight_scales_the_lines_and_photo_detail_darkens_the_features():
    from sketchify._learned import learned_parts
    from sketchify._styles import get_style

    img = synthetic_face(120)
    full = sketchify.sketch(img, style="learned-pencil", tone_weight=0.0, line_weight=1.0).ink
    light = sketchify.sketch(img, style="learned-pencil", tone_weight=0.0, line_weight=0.35).ink
    assert full.max() > 0.5
    np.testing.assert_allclose(light, 0.35 * full, atol=1e-6)
    params = dict(get_style("learned-pencil").params)
    for k in ("line_weight", "texture_strength", "texture"):
        params.pop(k)
    _, smooth = learned_parts(img, **{**params, "photo_detail": 0.0})
    _, detailed = learned_parts(img, **{**params, "photo_detail": 1.0})
    s = 120 / 100.0
    eye = _window(detailed, 33, 60, 4, s).mean() - _window(smooth, 33, 60, 4, s).mean()
    cheek = abs(_window(detailed, 30, 80, 3, s).mean() - _window(smooth, 30, 80, 3, s).mean())
    assert eye > 0.05 and eye > 4 * cheek, (eye, cheek)


def test_face_width_sets_the_scale_faces_are_drawn_at():
    img = synthetic_face(60)
    default = sketchify.sketch(img, style="learned").ink
    assert sketchify.get_style("learned").params["face_width"] == 160.0
    same = sketchify.sketch(img, style="learned", face_width=160.0).ink
    np.testing.assert_array_equal(default, same)
    larger = sketchify.sketch(img, style="learned", face_width=400.0).ink  # the 60 px face drawn at 4x
    assert np.abs(larger - default).max() > 0.1, "face_width did not reach the face redraw"
    with pytest.raises(ValueError, match="face_width"):
        sketchify.sketch(img, style="learned", face_width=10)
