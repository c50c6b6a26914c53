"""The drawing of a style against BSDS500 human boundaries: its SVG re-rendered (cairosvg) as one
binary map, scored with pyEdgeEval (one F point: the map is binary, so every threshold gives the
same F), with its path count, mean path length and time per photo.

    python benchmarks/eval_drawings.py --bsds path/to/BSDS500 --split val --styles ink learned \
        --out results/drawings

Also the raster drawing (``ink > 0.5`` of the style) as a second binary map, to show what
vectorizing costs or gains.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--split", default="val")
    ap.add_argument("--n", type=int, default=None, help="only the first N photos (default all)")
    ap.add_argument("--styles", nargs="+", default=["ink", "learned"])
    ap.add_argument("--refine-steps", type=int, default=None, help="override the styles' default refinement")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a style parameter for every style, e.g. --set line_low=0.35 --set nms=gradient")
    ap.add_argument("--nproc", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="results/drawings")
    a = ap.parse_args(argv)

    import cv2
    import torch

    import sketchify
    import vectorize
    from evaluation import render_svg
    from evaluation.bsds import list_bsds_images, score_bsds
    from sketchcore import load_image

    overrides = sketchify.parse_overrides(a.set)
    torch.set_num_threads(a.threads)
    cv2.setNumThreads(a.threads)
    images = list_bsds_images(a.bsds, a.split)[: a.n]
    out = Path(a.out)
    results = {}
    for style in a.styles:
        sketchify.get_style(style).ready()
        vec_dir, ras_dir = out / f"{style}_svg", out / f"{style}_raster"
        vec_dir.mkdir(parents=True, exist_ok=True)
        ras_dir.mkdir(parents=True, exist_ok=True)
        t_total, paths, lengths = 0.0, [], []
        for p in images:
            img = load_image(p)
            t0 = time.perf_counter()
            strokes, ink = sketchify.vectorize(img, style=style, refine_steps=a.refine_steps, **overrides)
            svg, _ = vectorize.to_svg(strokes, ink.shape[1], ink.shape[0])
            t_total += time.perf_counter() - t0
            mask = render_svg(svg, ink.shape[1], ink.shape[0])
            cv2.imwrite(str(vec_dir / f"{p.stem}.png"), mask.astype(np.uint8) * 255)
            cv2.imwrite(str(ras_dir / f"{p.stem}.png"), (ink > 0.5).astype(np.uint8) * 255)
            chains = strokes.chains()
            paths.append(len(chains))
            seg_len = strokes.lengths()
            lengths += [float(seg_len[c].sum()) for c in chains]
        names = [p.stem for p in images]
        res_vec = score_bsds(vec_dir, a.bsds, a.split, names=names, thresholds=3, nproc=a.nproc, nms=False)
        res_ras = score_bsds(ras_dir, a.bsds, a.split, names=names, thresholds=3, nproc=a.nproc, nms=False)
        results[style] = {"F_svg": res_vec["ODS_f1"], "P_svg": res_vec["ODS_precision"], "R_svg": res_vec["ODS_recall"],
                          "F_raster": res_ras["ODS_f1"], "paths_per_photo": float(np.mean(paths)),
                          "mean_path_length_px": float(np.mean(lengths)) if lengths else 0.0,
                          "svg_seconds_per_photo": t_total / len(images), "n": len(images),
                          "refine_steps": a.refine_steps, "set": overrides}
        print(style, json.dumps(results[style]), flush=True)
    (out / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"| style | F (SVG) | P | R | F (raster) | paths/photo | mean path length (px) | s/photo (SVG) |")
    print("|---|---|---|---|---|---|---|---|")
    for s, r in results.items():
        print(f"| {s} | {r['F_svg']:.3f} | {r['P_svg']:.3f} | {r['R_svg']:.3f} | {r['F_raster']:.3f} | "
              f"{r['paths_per_photo']:.0f} | {r['mean_path_length_px']:.1f} | {r['svg_seconds_per_photo']:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
