"""Precision of the paint-mode rasterizer in float32 against float64, per render size.

    python benchmarks/bench_paint_float32.py --photo chelsea --steps 60 --threads 1

Paints one photo (300 strokes at 128 px, ``--steps`` steps), then renders the strokes with
``vectorize.rasterize(mode="paint")`` in float32 (what ``Painting.render`` and the L1 use) and in
float64 at several widths, and prints the largest per-pixel difference, the fraction of pixels
off by more than 1/255, and the L1 to the photo (at 128 px) computed from each render. Before
the float64 prefix sums in the compositing, float32 lost 0.19 of a pixel at 512 px.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main() -> None:
    import torch

    from sketchify import paint
    from sketchify.demo import sample_photo
    from vectorize import rasterize

    ap = argparse.ArgumentParser()
    ap.add_argument("--photo", default="chelsea")
    ap.add_argument("--strokes", type=int, default=300)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--widths", type=int, nargs="+", default=[128, 256, 512, 1024])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=None, help="write the rows as JSON")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    photo = sample_photo(a.photo)
    p = paint(photo, strokes=a.strokes, steps=a.steps)
    s = p.strokes
    w0, h0 = int(s.meta["width"]), int(s.meta["height"])
    t = s.to_torch()
    rows = []
    print("| width | max abs diff | pixels off > 1/255 | L1 float32 | L1 float64 |\n|---|---|---|---|---|")
    for width in a.widths:
        height, k = round(h0 * width / w0), width / w0

        def render(dt):
            img = rasterize((t["control"] * k).to(dt), (t["radius"] * k).to(dt), t["opacity"].to(dt), height, width,
                            color=t["color"].to(dt), mode="paint")
            return img[0].permute(1, 2, 0).double().numpy()

        a32, a64 = render(torch.float32), render(torch.float64)
        d = np.abs(a32 - a64).max(-1)
        row = {"width": width, "max_abs_diff": float(d.max()), "frac_off": float((d > 1 / 255).mean())}
        if (width, height) == (w0, h0):
            import cv2

            ref = cv2.resize(photo, (w0, h0), interpolation=cv2.INTER_AREA).astype(np.float64)
            row.update(l1_float32=float(np.abs(a32 - ref).mean()), l1_float64=float(np.abs(a64 - ref).mean()))
        rows.append(row)
        l1 = (f"{row['l1_float32']:.5f} | {row['l1_float64']:.5f}" if "l1_float32" in row else "- | -")
        print(f"| {width} | {row['max_abs_diff']:.2e} | {row['frac_off']:.4f} | {l1} |", flush=True)
    if a.out:
        with open(a.out, "w") as f:
            json.dump({"photo": a.photo, "strokes": a.strokes, "steps": a.steps, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
