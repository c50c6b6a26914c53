"""The tone of a style as hatching (fixed angles, flow streamlines), stipples and one TSP line:
tone error and pen-up travel on A4 with a 0.3 mm pen, beside the raster ``pencil`` style.

    OMP_NUM_THREADS=1 python benchmarks/bench_tone_strokes.py                      # 3 photos, 500 px
    OMP_NUM_THREADS=1 python benchmarks/bench_tone_strokes.py --photos coffee --style shaded

For every photo: the style's tone map (what ``sketchify.vectorize`` draws as tone), drawn as
each kind of tone strokes with the spacing a 0.3 mm pen on A4 gets (``--tone`` and
``--hatch-direction`` of the command line, through ``sketchify.hatch_tone``), the strokes
rendered with cairosvg at source size with the pen's width, both blurred with a Gaussian of
sigma = 3 x the default hatch spacing (as ``bench_hatching.py``): the mean absolute error (ink
in [0, 1], lower is better) and the mean ink; the pen-up travel of the A4 SVG after the pen
order (mm), the pen-down length (mm), the chains (streamlines, dots, paths) and their mean
length (px), and the seconds from tone to strokes. The last row per photo is the raster
``pencil`` style's own ink against the same tone.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench_hatching beside it

import numpy as np  # noqa: E402

KINDS = [("hatch, fixed angles", "fixed", "hatch"), ("hatch, flow streamlines", "flow", "hatch"),
         ("stipple", "fixed", "stipple"), ("single line (TSP)", "fixed", "single-line")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--photos", default="astronaut,chelsea,coffee")
    ap.add_argument("--style", default="pencil")
    ap.add_argument("--side", type=int, default=500)
    ap.add_argument("--pen-mm", type=float, default=0.3)
    ap.add_argument("--kinds", nargs="+", default=[k[0] for k in KINDS], choices=[k[0] for k in KINDS],
                    help="which tone strokes (default: all)")
    ap.add_argument("--with-lines", action="store_true",
                    help="hatch as the SVG does, clear of the style's own lines (their halo)")
    a = ap.parse_args(argv)
    import cv2
    from bench_hatching import render  # the same cairosvg render as the hatching benchmark
    from scipy import ndimage as ndi

    cv2.setNumThreads(1)
    import sketchcore
    import sketchify
    import vectorize
    from sketchify.demo import sample_photo

    rows = []
    for photo in a.photos.split(","):
        img = sketchcore.resize_max_side(sample_photo(photo), a.side)
        h, w = img.shape[:2]
        spacing = max(2.0, round(max(h, w) / 200, 1))
        s_a4 = min(190.0 / w, 277.0 / h) if h >= w else min(277.0 / w, 190.0 / h)  # mm per source px
        pen_css_mm = a.pen_mm / s_a4 * 25.4 / 96  # the A4 pen, as mm at 1 source px = 1 CSS px
        blur = lambda x: ndi.gaussian_filter(x, 3 * spacing)  # noqa: E731
        im2, params = sketchify.prepare_image(img, a.style, None, {})
        _, line_ink, tone = sketchify.style_parts(im2, a.style, params)
        bt = blur(tone)
        pen = vectorize.pen_px(w, h, paper="a4", pen_width_mm=a.pen_mm)
        for name, direction, kind in [k for k in KINDS if k[0] in a.kinds]:
            t = time.perf_counter()
            strokes = sketchify.hatch_tone(tone, im2, spacing=None, direction=direction, pen=pen, kind=kind,
                                           lines=line_ink if a.with_lines else None)
            dt = time.perf_counter() - t
            ink = render(vectorize.to_svg(strokes, w, h, width_mode="pen", pen_width_mm=pen_css_mm)[0], w, h)
            _, rep = vectorize.to_svg(strokes, w, h, paper="a4")
            lengths = strokes.lengths()
            chains = strokes.chains()
            rows.append((photo, name, float(np.abs(blur(ink) - bt).mean()), float(ink.mean()), float(tone.mean()),
                         rep["travel_after"] * s_a4, float(lengths.sum()) * s_a4, len(chains),
                         float(lengths.sum()) / max(1, len(chains)), dt))
        raster = sketchify.sketch(img, style="pencil").ink
        rows.append((photo, "raster pencil", float(np.abs(blur(raster) - bt).mean()), float(raster.mean()),
                     float(tone.mean()), float("nan"), float("nan"), 0, float("nan"), float("nan")))
    print(f"# {a.style} tone, A4 with a {a.pen_mm} mm pen, {a.side} px photos\n")
    print("| photo | tone as | tone MAE | ink | tone mean | pen-up (mm) | pen-down (mm) | chains | mean chain (px) | s |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    fmt = lambda v: "-" if v != v else (f"{v:.0f}" if abs(v) >= 100 else f"{v:.3f}")  # noqa: E731
    for r in rows:
        print(f"| {r[0]} | {r[1]} | " + " | ".join(fmt(v) if isinstance(v, float) else str(v) for v in r[2:]) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
