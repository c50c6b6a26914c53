"""Hatching tone fidelity and per-style SVG economy on the scikit-image photos.

    OMP_NUM_THREADS=1 python benchmarks/bench_hatching.py                  # 3 photos, 500 px
    OMP_NUM_THREADS=1 python benchmarks/bench_hatching.py --photos astronaut --styles shaded

Table 1 (tone): the style's tone map (what ``sketchify.vectorize`` hatches) against the rendered
hatching layer alone (cairosvg, source-pixel size), both blurred with a Gaussian of sigma = 3 x
the hatch spacing: mean absolute error (ink in [0, 1], lower is better) and mean ink of each,
(a) on screen (``width_mode="variable"``, the 1 px hatch width) and (b) as on A4 paper with a
0.3 mm pen (rendered at source size with the pen width scaled by the A4 fit) with sketchify's
default spacing (the longer side / 200 px) and (c) with ``vectorize.hatch(tone, pen=...)``:
spacing from the pen (``vectorize.pen_spacing``) and the tone remapped to the pen's coverage;
beside it the raster ``pencil`` style's own ink against the same tone map.

Table 2 (per style): paths, segments and pen-up distance of the A4 SVG (``paper="a4"``), time
of photo -> strokes -> SVG, and fidelity: F of the rendered screen SVG (ink > 0.5) against the
style's own ink map (> 0.5), a pixel matching within 2 px.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402


def render(svg: str, w: int, h: int) -> np.ndarray:
    """Ink (1 - grey) of an SVG rendered at w x h with cairosvg."""
    import cairosvg
    from PIL import Image

    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=w, output_height=h, background_color="#ffffff")
    return 1.0 - np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L"), np.float32) / 255.0


def f_within(pred: np.ndarray, gt: np.ndarray, tol: float = 2.0) -> float:
    from scipy import ndimage as ndi

    if not pred.any() or not gt.any():
        return float(pred.any() == gt.any())
    p = float((ndi.distance_transform_edt(~gt)[pred] <= tol).mean())
    r = float((ndi.distance_transform_edt(~pred)[gt] <= tol).mean())
    return 2 * p * r / max(p + r, 1e-12)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--photos", default="astronaut,chelsea,coffee")
    ap.add_argument("--styles", default="shaded,xdog,pencil,ink")
    ap.add_argument("--side", type=int, default=500)
    ap.add_argument("--pen-mm", type=float, default=0.3)
    a = ap.parse_args(argv)
    import cv2
    from scipy import ndimage as ndi

    cv2.setNumThreads(1)
    import sketchcore
    import sketchify
    import vectorize
    from sketchify import hatch_tone as _hatch, prepare_image as _prepare, style_parts as _style_parts
    from sketchify.demo import sample_photo

    tone_rows, style_rows = [], []
    for photo in a.photos.split(","):
        img = sketchcore.resize_max_side(sample_photo(photo), a.side)
        h, w = img.shape[:2]
        spacing = max(2.0, round(max(h, w) / 200, 1))  # sketchify's default hatch spacing
        s_a4 = min(190.0 / w, 277.0 / h) if h >= w else min(277.0 / w, 190.0 / h)  # mm per source px
        pen_css_mm = a.pen_mm / s_a4 * 25.4 / 96  # the A4 pen, as mm at 1 source px = 1 CSS px
        blur = lambda x: ndi.gaussian_filter(x, 3 * spacing)  # noqa: E731
        pencil_ink = sketchify.sketch(img, style="pencil").ink
        for style in a.styles.split(","):
            t = time.perf_counter()
            strokes, ink = sketchify.vectorize(img, style=style)
            svg_a4, rep = vectorize.to_svg(strokes, w, h, paper="a4")
            dt = time.perf_counter() - t
            screen, _ = vectorize.to_svg(strokes, w, h)
            fid = f_within(render(screen, w, h) > 0.5, np.asarray(ink) > 0.5)
            style_rows.append((photo, style, rep["paths"], rep["segments"], rep["travel_after"], dt, fid))
            if style not in ("shaded", "pencil", "xdog", "learned-pencil"):
                continue
            im2, params = _prepare(img, style, None, {})
            _, _, tone = _style_parts(im2, style, params)
            hat = _hatch(tone, im2, spacing=None, direction="fixed")
            if not len(hat):
                continue
            bt = blur(tone)
            scr = render(vectorize.to_svg(hat, w, h)[0], w, h)
            pap = render(vectorize.to_svg(hat, w, h, width_mode="pen", pen_width_mm=pen_css_mm)[0], w, h)
            pen = vectorize.pen_px(w, h, paper="a4", pen_width_mm=a.pen_mm)
            hat_pen = vectorize.hatch(tone, pen=pen)  # spacing and tone from the pen on A4
            pap2 = render(vectorize.to_svg(hat_pen, w, h, width_mode="pen", pen_width_mm=pen_css_mm)[0], w, h)
            row = [photo, style, spacing, vectorize.pen_spacing(pen), float(tone.mean())]
            for r in (scr, pap, pap2):
                row += [float(np.abs(blur(r) - bt).mean()), float(r.mean())]
            row += [float(np.abs(blur(pencil_ink) - bt).mean()) if style == "pencil" else float("nan")]
            tone_rows.append(row)
    print(f"Tone (sigma = 3 x spacing; A4 pen {a.pen_mm} mm)\n")
    print("| photo | style | spacing (px) | pen spacing (px) | tone mean | MAE screen | ink screen | MAE A4 pen "
          "| ink A4 pen | MAE A4 pen, pen spacing | ink A4 pen, pen spacing | MAE raster pencil |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in tone_rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.1f} | {r[3]:.2f} | "
              + " | ".join("–" if v != v else f"{v:.3f}" for v in r[4:]) + " |")
    print("\nPer style (A4 SVG)\n")
    print("| photo | style | paths | segments | pen-up (px) | time (s) | F within 2 px |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in style_rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.0f} | {r[5]:.2f} | {r[6]:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
