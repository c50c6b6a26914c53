"""Write docs/vector_gallery.jpg: photo | ink map | traced SVG re-rendered (cairosvg), per photo.

    python benchmarks/make_vector_gallery.py --out docs/vector_gallery.jpg
"""

from __future__ import annotations

import argparse
import io
import time

import numpy as np

import sketchify
import vectorize
from sketchcore import contact_sheet, stack_rows
from sketchify.demo import sample_photo


def main() -> None:
    import cairosvg
    from PIL import Image

    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/vector_gallery.jpg")
    ap.add_argument("--photos", nargs="+", default=["astronaut", "chelsea", "coffee"])
    ap.add_argument("--style", default="ink")
    ap.add_argument("--height", type=int, default=300)
    a = ap.parse_args()
    rows = []
    for name in a.photos:
        img = sample_photo(name)
        t0 = time.perf_counter()
        strokes, ink = sketchify.vectorize(img, style=a.style)
        dt = time.perf_counter() - t0
        svg, rep = vectorize.to_svg(strokes, ink.shape[1], ink.shape[0])
        png = cairosvg.svg2png(bytestring=svg.encode(), output_width=ink.shape[1],
                               output_height=ink.shape[0], background_color="#ffffff")
        ren = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), np.float32) / 255.0
        labels = [name, f"ink map ({a.style})", f"SVG {rep['paths']} paths {rep['segments']} segs "
                  f"{dt:.1f}s"]
        rows.append(contact_sheet([img, 1 - ink, ren], labels, height=a.height))
        print(name, rep, f"{dt:.2f} s")
    sketchify.save_image(a.out, stack_rows(rows), quality=88)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
