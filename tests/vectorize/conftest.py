import io

import numpy as np
import pytest


def render_svg(svg_text: str, width: int, height: int) -> np.ndarray:
    """Re-render SVG with a real renderer; returns ink (1 = black) float (H, W).

    resvg (resvg-py) for pixel-sized SVG; cairosvg for SVG sized in millimetres, which
    resvg-py 0.5 rejects ("SVG has an invalid size") although the SVG is valid.
    """
    from PIL import Image

    if 'mm"' in svg_text.split("viewBox")[0]:
        cairosvg = pytest.importorskip("cairosvg")
        png = cairosvg.svg2png(bytestring=svg_text.encode(), output_width=width,
                               output_height=height, background_color="#ffffff")
    else:
        resvg = pytest.importorskip("resvg_py")
        png = resvg.svg_to_bytes(svg_string=svg_text, background="#ffffff", width=width, height=height)
    im = np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L"), np.float32) / 255.0
    return 1.0 - im


@pytest.fixture
def render():
    """The real-renderer check every SVG test uses."""
    return render_svg


@pytest.fixture
def line_art():
    """A drawing: two crossing lines, a circle and an S curve, 5 px thick (cv2 thickness 3); ink float (120, 160)."""
    import cv2

    img = np.zeros((120, 160), np.uint8)
    cv2.line(img, (10, 60), (150, 60), 255, 3)
    cv2.line(img, (80, 10), (80, 110), 255, 3)
    cv2.circle(img, (35, 30), 15, 255, 3)
    t = np.linspace(0, 1, 80)
    pts = np.stack([110 + 30 * np.sin(2 * np.pi * t), 75 + 35 * t], 1).astype(np.int32)
    cv2.polylines(img, [pts], False, 255, 3)
    return (img / 255.0).astype(np.float32)
