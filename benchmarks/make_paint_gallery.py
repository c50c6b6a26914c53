"""Painting gallery: one photo in every style at 100 and 300 strokes, each raster render
beside its SVG re-rendered with cairosvg, rendered at 512 px wide (optimised at 128).

    python benchmarks/make_paint_gallery.py --photo chelsea --steps 300 -o docs/paint_gallery.jpg

One row per style: 100 strokes raster | SVG, 300 strokes raster | SVG; the photo is the first
row. Prints the L1 (at the 128 px optimisation size) and time of each painting.
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import numpy as np


def main() -> None:
    import cairosvg
    import torch
    from PIL import Image

    from sketchcore import contact_sheet, stack_rows
    from sketchify import paint, save_image
    from sketchify.demo import sample_photo
    from painting import BRUSHES

    ap = argparse.ArgumentParser()
    ap.add_argument("--photo", default="chelsea")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("-o", "--output", default="docs/paint_gallery.jpg")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    photo = sample_photo(a.photo)
    rows = [contact_sheet([photo], [f"photo ({a.photo})"], height=180)]
    table = []
    for style in BRUSHES:
        tiles, labels = [], []
        for n in (100, 300):
            p = paint(photo, strokes=n, brush=style, steps=a.steps)
            ras = p.render(a.width)
            png = cairosvg.svg2png(bytestring=p.svg(a.width).encode(), output_width=ras.shape[1],
                                   output_height=ras.shape[0])
            svg = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), np.float32) / 255
            lab = f"{style}, {n}"
            table.append((style, n, p.info["l1"], p.info["seconds"], float(np.abs(svg - ras).mean())))
            print(lab, f"L1 {p.info['l1']:.4f}, {p.info['seconds']:.1f} s", flush=True)
            tiles += [ras, svg]
            labels += [f"{lab} raster", f"{lab} SVG"]
        rows.append(contact_sheet(tiles, labels, height=180))
    print(f"\n{a.photo}, {a.steps} steps, optimised at 128 px, rendered at {a.width} px\n")
    print("| style | strokes | L1 | s | SVG vs raster mean abs |\n|---|---|---|---|---|")
    for st, n, l1, sec, d in table:
        print(f"| {st} | {n} | {l1:.4f} | {sec:.1f} | {d:.3f} |")
    save_image(a.output, stack_rows(rows), quality=85)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
