"""Painting benchmark: mean L1 between photo and painting, and time per image, for direct
optimisation at several step counts (and the painter network if one is given).

    python benchmarks/bench_paint.py --bsds ../shared/data/bsds500 --n 5 --strokes 300 --steps 100 300 1000
    python benchmarks/bench_paint.py --bsds ../shared/data/bsds500 --n 3 --backends --steps 30
    python benchmarks/bench_paint.py --bsds ../shared/data/bsds500 --n 10 --strokes 100 300 --steps 300 \
        --style smooth medium coarse short thin short-thin noisy   # every brush at 100 and 300 strokes

Photos: the first ``--n`` BSDS500 *val* photos resized to 128x128 (natural scenes, like the
paper's landscapes). L1 is the mean absolute difference per pixel and channel in [0, 1] at
128x128, the paper's measure (its table, landscapes, 300 strokes: network 0.048, +100-step
fine-tune 0.023; Learning to Paint 0.041, Stylized Neural Painting 0.055, Paint Transformer
0.092). Each step count is its own run from the grid initialisation.

``--backends`` instead times the fused numba kernel against the torch formulation of the
guidance loss, interleaved on the same photos in one run, and prints the ratio (their L1 is
the same up to float rounding).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import cv2
import numpy as np


def main() -> None:
    import torch

    from sketchify import load_image, paint

    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--n", type=int, default=5)
    ap.add_argument("--split", default="val", choices=["train", "val"],
                    help="BSDS500 split of the photos (train: how well a network fits what it trained on)")
    ap.add_argument("--strokes", type=int, nargs="+", default=[300])
    ap.add_argument("--steps", type=int, nargs="+", default=[100, 300, 1000])
    ap.add_argument("--style", nargs="+", default=["medium"])
    ap.add_argument("--backends", action="store_true", help="time numba against torch (same run)")
    ap.add_argument("--painter", default=None, help="painter network checkpoint: adds its rows")
    ap.add_argument("--finetune", type=int, nargs="+", default=[100],
                    help="fine-tune steps from the painter network's strokes (one row each)")
    ap.add_argument("--painter-colours", nargs="+", default=["solve", "network"], choices=["solve", "network"],
                    help="painter rows with the least-squares colours of its shapes and/or its own colours")
    ap.add_argument("--relocate-every", type=int, default=25, help="0: the paper's plain optimisation")
    ap.add_argument("--lr", type=float, default=0.05, help="Adam learning rate on the stroke logits")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=None, help="write results JSON here")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    files = sorted((Path(a.bsds) / "images" / a.split).glob("*.jpg"))[: a.n]
    photos = [cv2.resize(load_image(f), (128, 128), interpolation=cv2.INTER_AREA) for f in files]
    rows = {}
    if a.backends:
        a.strokes = a.strokes[0]
        t0 = time.perf_counter()
        paint(photos[0], strokes=a.strokes, size=128, steps=2, backend="numba")  # compile / warm up
        print(f"first numba call (compiles the kernel unless numba's disk cache has it): "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
        ts = {"torch": [], "numba": []}
        for ph in photos:
            for be in ts:
                t0 = time.perf_counter()
                p = paint(ph, strokes=a.strokes, brush=a.style[0], size=128, steps=a.steps[0], backend=be,
                          relocate_every=a.relocate_every, lr=a.lr)
                ts[be].append(time.perf_counter() - t0)
                print(be, f"{ts[be][-1]:.2f} s, L1 {p.info['l1']:.4f}", flush=True)
        tt, tn = float(np.sum(ts["torch"])), float(np.sum(ts["numba"]))
        print(f"\n{len(photos)} photos x {a.steps[0]} steps, {a.strokes} strokes, style {a.style[0]}, "
              f"torch threads {a.threads}: torch {tt / len(photos) / a.steps[0] * 1e3:.0f} ms/step, "
              f"numba {tn / len(photos) / a.steps[0] * 1e3:.0f} ms/step, ratio torch/numba {tt / tn:.1f}x")
        return
    many = len(a.strokes) > 1
    runs = [(f"{st}, direct, {s} steps" + (f", {n} strokes" if many else ""), dict(steps=s, brush=st, strokes=n))
            for n in a.strokes for st in a.style for s in a.steps if s > 0]  # --steps 0: no direct rows
    if a.painter:
        n = a.strokes[0]
        for pc in a.painter_colours:
            tag = "" if pc == "network" else ", solved colours"
            kw = dict(painter=a.painter, brush=a.style[0], strokes=n, painter_colours=pc)
            runs += [(f"painter network{tag}", dict(kw, finetune_steps=0))]
            runs += [(f"painter{tag} + {k}-step fine-tune", dict(kw, finetune_steps=k)) for k in a.finetune if k > 0]
    # warm-up, untimed: numba loads (or first compiles) its kernels, the painter is read once
    paint(photos[0], size=32, strokes=8, steps=2)
    if a.painter:
        paint(photos[0], size=128, painter=a.painter, finetune_steps=1, painter_colours="solve")
    for name, kw in runs:
        l1s, ts = [], []
        for ph in photos:
            t0 = time.perf_counter()
            p = paint(ph, size=128, relocate_every=a.relocate_every, lr=a.lr, **kw)
            ts.append(time.perf_counter() - t0)
            l1s.append(p.info["l1"])
        rows[name] = {"l1": float(np.mean(l1s)), "seconds": float(np.mean(ts)),
                      "l1_per_photo": [round(x, 4) for x in l1s], "seconds_per_photo": [round(x, 2) for x in ts]}
        print(name, {k: rows[name][k] for k in ("l1", "seconds")}, flush=True)
        if a.out:  # after every row, so a long run that is stopped keeps what it measured
            Path(a.out).write_text(json.dumps({"args": vars(a), "rows": rows}, indent=2) + "\n")
    print(f"\n{len(photos)} BSDS500 {a.split} photos at 128x128, {a.strokes} strokes, lr {a.lr}, relocation every "
          f"{a.relocate_every} steps; "
          f"{platform.machine()}, torch threads {a.threads}\n")
    print("| method | L1 | s/image |\n|---|---|---|")
    for n, r in rows.items():
        print(f"| {n} | {r['l1']:.4f} | {r['seconds']:.1f} |")
    if a.out:
        Path(a.out).write_text(json.dumps({"args": vars(a), "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
