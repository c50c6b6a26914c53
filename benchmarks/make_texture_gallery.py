"""Texture gallery: one photo painted in every brush style (300 strokes, optimised at 128 px),
each rendered at 512 px flat and with the oil texture (thin-plate spline per stroke), plus the
impasto and knife textures on the first style.

    python benchmarks/make_texture_gallery.py --photo chelsea -o docs/texture_gallery.jpg

Prints the L1 (at 128 px), the painting time and the time of each 512 px render.
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    import torch

    from painting import BRUSHES
    from sketchcore import contact_sheet, stack_rows
    from sketchify import paint, save_image
    from sketchify.demo import sample_photo

    ap = argparse.ArgumentParser()
    ap.add_argument("--photo", default="chelsea")
    ap.add_argument("--strokes", type=int, default=300)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--width", type=int, default=512)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--brushes", nargs="+", default=list(BRUSHES))
    ap.add_argument("-o", "--output", default="docs/texture_gallery.jpg")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    photo = sample_photo(a.photo)
    rows = [contact_sheet([photo], [f"photo ({a.photo})"], height=200)]
    print("| brush | L1 (128 px) | paint s | flat render s | oil render s |\n|---|---|---|---|---|")
    for i, brush in enumerate(a.brushes):
        p = paint(photo, strokes=a.strokes, brush=brush, steps=a.steps)
        t = time.perf_counter()
        flat = p.render(a.width)
        t_flat = time.perf_counter() - t
        t = time.perf_counter()
        oil = p.render(a.width, texture="oil")
        t_oil = time.perf_counter() - t
        tiles, labels = [flat, oil], [f"{brush}, flat", f"{brush}, --texture oil"]
        if i == 0:
            for kind in ("impasto", "knife"):
                tiles.append(p.render(a.width, texture=kind))
                labels.append(f"{brush}, --texture {kind}")
        rows.append(contact_sheet(tiles, labels, height=200))
        print(f"| {brush} | {p.info['l1']:.4f} | {p.info['seconds']:.1f} | {t_flat:.2f} | {t_oil:.2f} |", flush=True)
    save_image(a.output, stack_rows(rows), quality=85)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
