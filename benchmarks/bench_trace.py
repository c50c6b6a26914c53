"""Compare Sketchify's centerline tracer with potrace, autotrace -centerline and vtracer.

    python benchmarks/bench_trace.py --bsds ../shared/data/bsds500 --cufs ../shared/data/cufs_student \
        --n-bsds 20 --n-cufs 5 [--megapixels 0.25]

Inputs: the ``ink`` style (FDoG) line maps of BSDS500 *val* photos resized to ``--megapixels``,
and CUFS artist sketches (train split) thresholded. Every tracer gets the same binarized line
map (black ink on white). Each SVG is re-rendered with cairosvg at the input size and compared
with that map: IoU and symmetric mean chamfer distance (px), plus the number of paths and
Bézier/line segments, SVG bytes and wall time (outside tools include their process start).
Ratios are to autotrace centerline, measured in one run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import sketchify
import vectorize
from sketchify import load_image

from evaluation import TRACERS, count_paths_segments, fidelity
from evaluation import render_svg as render
from evaluation import tracers_available as available

def inputs(a):
    import cv2

    out = []
    if a.bsds:
        imgs = sorted((Path(a.bsds) / "images" / "val").glob("*.jpg"))[: a.n_bsds]
        for p in imgs:
            img = load_image(p)
            s = np.sqrt(a.megapixels * 1e6 / (img.shape[0] * img.shape[1]))
            img = cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)),
                             interpolation=cv2.INTER_CUBIC).clip(0, 1)
            ink = sketchify.sketch(img, style="ink").ink
            out.append((f"bsds/{p.stem}", vectorize.binarize(ink)))
    if a.cufs:
        for p in sorted((Path(a.cufs) / "train" / "sketches").glob("*.jpg"))[: a.n_cufs]:
            g = load_image(p, mode="gray")
            out.append((f"cufs/{p.stem}", vectorize.binarize(1 - g, threshold=0.5)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds")
    ap.add_argument("--cufs")
    ap.add_argument("--n-bsds", type=int, default=20)
    ap.add_argument("--n-cufs", type=int, default=5)
    ap.add_argument("--megapixels", type=float, default=0.25)
    a = ap.parse_args()
    ok = available()
    for name, good in ok.items():
        if not good:
            print(f"skipped {name}: not installed", file=sys.stderr)
    data = inputs(a)
    if not data:
        sys.exit("give --bsds and/or --cufs")
    rows = {m: [] for m in TRACERS if ok[m]}
    with tempfile.TemporaryDirectory() as tmp:
        for label, mask in data:
            for m in rows:
                t0 = time.perf_counter()
                svg = TRACERS[m](mask, tmp)
                dt = time.perf_counter() - t0
                ren = render(svg, mask.shape[1], mask.shape[0])
                iou, ch = fidelity(mask, ren)
                n_p, n_s = count_paths_segments(svg)
                rows[m].append((label, iou, ch, n_p, n_s, len(svg.encode()), dt))
    for subset in ("bsds", "cufs"):
        sel = {m: [r for r in rs if r[0].startswith(subset)] for m, rs in rows.items()}
        if not any(sel.values()):
            continue
        n = len(next(iter(sel.values())))
        print(f"\n### {subset}: {n} line maps ({'%.2f MP' % a.megapixels if subset == 'bsds' else 'CUFS sketches, 200x250'})\n")
        print("| tracer | IoU | chamfer px | paths | segments | SVG bytes | time ms | segments ×autotrace | time ×autotrace |")
        print("|---|---|---|---|---|---|---|---|---|")
        base = sel.get("autotrace-centerline")
        bseg = np.mean([r[4] for r in base]) if base else np.nan
        btime = np.mean([r[6] for r in base]) if base else np.nan
        for m, rs in sel.items():
            v = np.array([r[1:] for r in rs], dtype=np.float64)
            mean = v.mean(0)
            print(f"| {m} | {mean[0]:.3f} | {mean[1]:.2f} | {mean[2]:.0f} | {mean[3]:.0f} | {mean[4]:.0f} | "
                  f"{mean[5] * 1e3:.0f} | {mean[3] / bseg:.2f} | {mean[5] / btime:.2f} |")


if __name__ == "__main__":
    main()
