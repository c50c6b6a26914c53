"""With a paper and a pen, the hatching of a tone style is spaced from the pen width."""

import numpy as np

import sketchify


def _photo():
    y, x = np.mgrid[0:120, 0:160].astype(np.float32)
    img = np.stack([0.3 + 0.6 * x / 160] * 3, -1).astype(np.float32)  # a grey ramp: tone to hatch
    img[30:90, 40:120] *= 0.5
    return img


def test_a_thicker_pen_gets_fewer_hatching_lines():
    img = _photo()
    thin, _ = sketchify.vectorize(img, style="shaded", paper="a4", pen_width_mm=0.2)
    thick, _ = sketchify.vectorize(img, style="shaded", paper="a4", pen_width_mm=0.8)
    n_thin, n_thick = thin.meta["hatching_strokes"], thick.meta["hatching_strokes"]
    assert n_thin > 1.5 * n_thick > 0


def test_explicit_spacing_wins_and_no_paper_keeps_the_pixel_spacing():
    img = _photo()
    a, _ = sketchify.vectorize(img, style="shaded", paper="a4", pen_width_mm=0.8, hatch_spacing=3.0)
    b, _ = sketchify.vectorize(img, style="shaded", hatch_spacing=3.0)
    assert a.meta["hatching_strokes"] == b.meta["hatching_strokes"]
    c, _ = sketchify.vectorize(img, style="shaded")
    d, _ = sketchify.vectorize(img, style="shaded", paper=None)
    assert c.meta["hatching_strokes"] == d.meta["hatching_strokes"]
