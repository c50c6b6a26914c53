"""Write docs/gallery.jpg: sample photos (scikit-image, offline) beside every style.

    python benchmarks/make_gallery.py --out docs/gallery.jpg
"""

from __future__ import annotations

import argparse

import sketchify
from sketchcore import contact_sheet, stack_rows
from sketchify.demo import sample_photo


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/gallery.jpg")
    ap.add_argument("--photos", nargs="+", default=["astronaut", "chelsea", "coffee"])
    ap.add_argument("--styles", nargs="+", default=list(sketchify.STYLES))
    ap.add_argument("--height", type=int, default=300)
    a = ap.parse_args()
    rows = []
    for name in a.photos:
        img = sample_photo(name)
        tiles, labels = [img], [name]
        for st in a.styles:
            tiles.append(sketchify.sketch(img, style=st).rendered)
            labels.append(st)
        rows.append(contact_sheet(tiles, labels, height=a.height))
    sketchify.save_image(a.out, stack_rows(rows), quality=88)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
