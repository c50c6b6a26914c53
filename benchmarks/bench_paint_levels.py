"""Coarse-to-fine painting with the shipped painter network (``paint_levels``): L1 and seconds
per photo at several canvas sizes and stroke budgets, against the network alone and the
default direct optimisation.

    python benchmarks/bench_paint_levels.py --bsds ../shared/data/bsds500 --n 5 --config 512:2000 128:300 \
        --finetune 0 30 --threads 2
    python benchmarks/bench_paint_levels.py --photos a.jpg b.jpg --config 1024:5000 --finetune 0

Photos: the first ``--n`` BSDS500 photos of ``--split`` (sorted by name) at their own size, or
``--photos``. Each ``--config SIZE:STROKES`` paints on a canvas whose longer side is SIZE (the
photo's aspect kept) with at most STROKES strokes, once per ``--finetune`` step count. L1 is
the mean absolute difference per pixel and channel in [0, 1] between the painting's canvas at
that size and the photo resized to it (``cv2.INTER_AREA``), as ``bench_paint.py`` and
``docs/results.md`` measure it (``info["l1"]``); ``--check-render`` also renders the first
photo's painting with ``render_painting`` and prints both.

``--baselines`` adds, at 128 px: ``sketchify.paint(photo)`` with its defaults (300 strokes,
300 ``medium`` steps) and the network alone with solved colours
(``sketchify.paint(photo, painter="default", finetune_steps=0)``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def _photos(a):
    from sketchify import load_image

    if a.photos:
        files = [Path(p) for p in a.photos]
    else:
        files = sorted((Path(a.bsds) / "images" / a.split).glob("*.jpg"))[: a.n]
    if not files:
        raise SystemExit("no photos found")
    return files, [load_image(f) for f in files]


def _row(name, results, info_levels=None):
    l1 = [r["l1"] for r in results]
    s = [r["seconds"] for r in results]
    row = {"l1": float(np.mean(l1)), "seconds": float(np.mean(s)), "l1_per_photo": [round(x, 4) for x in l1],
           "seconds_per_photo": [round(x, 2) for x in s]}
    if info_levels is not None:
        row["levels"] = [int(round(x)) for x in np.mean(np.asarray(info_levels), 0)]
    print(name, {k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
    return row


def _check_render(p, photo, size, width=None):
    """The L1 of ``render_painting`` at the canvas size against ``info["l1"]``, and the time of
    a render ``width`` px wide (default: the canvas)."""
    import cv2

    from painting import render_painting

    w, h = p.info["width"], p.info["height"]
    ras = render_painting(p.strokes)
    tgt = cv2.resize(photo, (w, h), interpolation=cv2.INTER_AREA)
    t0 = time.perf_counter()
    render_painting(p.strokes, width or w)
    print(f"  render_painting at {w}x{h}: L1 {np.abs(ras - tgt).mean():.4f} (info l1 {p.info['l1']:.4f}); "
          f"{width or w} px wide in {time.perf_counter() - t0:.1f} s", flush=True)


def main() -> None:
    import torch

    import gan
    import sketchify

    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds", default=None)
    ap.add_argument("--split", default="val", choices=["train", "val"])
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--photos", nargs="+", default=None, help="photo files instead of --bsds")
    ap.add_argument("--config", nargs="+", default=["512:2000", "128:300"], help="SIZE:STROKES pairs")
    ap.add_argument("--finetune", type=int, nargs="+", default=[0], help="fine-tune steps (one row each)")
    ap.add_argument("--level-steps", type=int, nargs="+", default=[0],
                    help="each level's own fine-tune steps at its resolution (one row each)")
    ap.add_argument("--threshold", type=float, default=0.02)
    ap.add_argument("--baselines", action="store_true", help="sketchify.paint rows at 128 px")
    ap.add_argument("--check-render", action="store_true")
    ap.add_argument("--render-width", type=int, default=None, help="--check-render: time a render this wide")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=None, help="write results JSON here")
    a = ap.parse_args()
    if not a.photos and not a.bsds:
        ap.error("give --bsds DIR or --photos FILE ...")
    torch.set_num_threads(a.threads)
    from painting import paint_levels

    files, photos = _photos(a)
    net, _ = gan.cached_painter(gan.DEFAULT_PAINTER)
    net.eval()

    def predict(x):  # (N, 3, 128, 128) float32 in [0, 1] -> (N, 300, 13): the network's own input
        with torch.no_grad():
            return net(x)

    paint_levels(photos[0][:64, :64], predict, strokes=50, size=64)  # warm up numba and the network
    rows = {}
    for cfg in a.config:
        size, strokes = (int(v) for v in cfg.split(":"))
        for ft, ls in [(ft, ls) for ft in a.finetune for ls in a.level_steps]:
            res, lev = [], []
            for i, img in enumerate(photos):
                p = paint_levels(img, predict, strokes=strokes, size=size, finetune_steps=ft, level_steps=ls,
                                 threshold=a.threshold)
                res.append(p.info)
                lev.append(p.info["levels"])
                if a.check_render and i == 0:
                    _check_render(p, img, size, a.render_width)
            name = f"levels {size} px, {strokes} strokes, {ls} steps per level, {ft} joint steps"
            rows[name] = _row(f"{size}/{strokes}/level{ls}/ft{ft}", res, lev)
    if a.baselines:
        for name, kw in (("network alone, solved colours, 128 px", dict(method="network", finetune_steps=0)),
                         ("network + 100 fine-tune steps, 128 px", dict(method="network")),
                         ("direct optimisation, 300 medium steps (the default before 2026-12-20), 128 px",
                          dict(method="optimize")),
                         ("sketchify.paint defaults (levels, 50 steps per level), 128 px", {})):
            rows[name] = _row(name, [sketchify.paint(img, **kw).info for img in photos])
    print(f"\n{len(photos)} photos ({', '.join(f.name for f in files)}), {a.threads} thread(s)\n")
    print("| method | L1 (at canvas size) | s/photo | strokes per level |\n|---|---|---|---|")
    for n, r in rows.items():
        print(f"| {n} | {r['l1']:.4f} | {r['seconds']:.1f} | {', '.join(map(str, r.get('levels', []))) or '-'} |")
    if a.out:
        Path(a.out).write_text(json.dumps({"threads": a.threads, "photos": [f.name for f in files], "rows": rows},
                                          indent=1))


if __name__ == "__main__":
    main()
