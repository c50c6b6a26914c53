"""Hatching with a pen: spacing from the pen width on paper, coverage matching the tone."""

import io

import numpy as np
import pytest

from vectorize import hatch, pen_px, pen_spacing, to_svg


def test_pen_px_follows_the_paper_fit():
    # 500 x 500 on A4 (190 mm wide inside 10 mm margins): 0.38 mm per px
    assert pen_px(500, 500, paper="a4", pen_width_mm=0.38) == pytest.approx(1.0)
    assert pen_px(400, 300, paper="a4") == pytest.approx(pen_px(300, 400, paper="a4"))  # landscape on landscape
    assert pen_spacing(1.0) > 1.0 and pen_spacing(2.0) == pytest.approx(2 * pen_spacing(1.0))
    with pytest.raises(ValueError):
        pen_px(10, 10, paper="b9")
    with pytest.raises(ValueError):
        hatch(np.zeros((8, 8), np.float32), pen=-1.0)


@pytest.mark.parametrize("value", [0.2, 0.5])
def test_pen_coverage_matches_a_flat_tone(value):
    cairosvg = pytest.importorskip("cairosvg")
    from PIL import Image

    size, pen = 160, 0.8
    t = np.full((size, size), value, np.float32)
    s = hatch(t, pen=pen)
    svg, _ = to_svg(s, size, size, width_mode="pen", pen_width_mm=pen * 25.4 / 96)
    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=size, output_height=size, background_color="#ffffff")
    ink = 1 - np.asarray(Image.open(io.BytesIO(png)).convert("L"), np.float32) / 255
    inner = ink[20:-20, 20:-20].mean()
    assert abs(inner - value) < 0.08


def test_white_gives_no_pen_hatching():
    assert len(hatch(np.zeros((50, 50), np.float32), pen=0.7)) == 0
