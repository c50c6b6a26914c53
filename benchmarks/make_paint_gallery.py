"""Painting gallery: one photo in every style (300 strokes) and at 100 strokes, each raster
render beside its SVG re-rendered with cairosvg, at 512 px wide.

    python benchmarks/make_paint_gallery.py --photo chelsea --steps 200 -o docs/paint_gallery.jpg
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    import cairosvg
    import torch
    from PIL import Image

    from sketchify import paint, save_image
    from sketchify.demo import contact_sheet, sample_photo, stack_rows
    from vectorize import PAINT_STYLES

    ap = argparse.ArgumentParser()
    ap.add_argument("--photo", default="chelsea")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("-o", "--output", default="docs/paint_gallery.jpg")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    photo = sample_photo(a.photo)
    runs = [(s, 300) for s in PAINT_STYLES] + [("medium", 100)]
    rows = []
    for style, n in runs:
        p = paint(photo, strokes=n, style=style, steps=a.steps)
        ras = p.render(a.width)
        png = cairosvg.svg2png(bytestring=p.svg(a.width).encode(), output_width=ras.shape[1],
                               output_height=ras.shape[0])
        svg = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), np.float32) / 255
        lab = f"{style}, {n} strokes"
        print(lab, f"L1 {p.info['l1']:.4f}, {p.info['seconds']:.0f} s", flush=True)
        rows.append(contact_sheet([photo, ras, svg], ["photo", f"{lab} (raster)", f"{lab} (SVG)"], height=180))
    save_image(a.output, stack_rows(rows), quality=85)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
