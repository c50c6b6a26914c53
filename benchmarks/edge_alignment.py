"""Where an outline network's maps sit against the human boundaries: for every side output and
the fused map, the integer shift (dy, dx) of the annotators' mean boundary map that correlates
best with the network's map, summed over a few BSDS500 photos; optionally the ODS / OIS / AP of
the fused map rolled by a few shifts.

    python benchmarks/edge_alignment.py --model checkpoints/edges_v2_ctrl/last.pt \
        --bsds path/to/BSDS500 --split train --n 8
    python benchmarks/edge_alignment.py --model checkpoints/edges_v2_ctrl/last.pt \
        --bsds path/to/BSDS500 --split val --n 10 --roll=0,0 --roll=-1,-1

A diagnostic (docs/results.md, "Side outputs on their pixels"), not a number to report.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--split", default="train")
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--radius", type=int, default=4, help="largest shift tried, px")
    ap.add_argument("--roll", action="append", default=[], help="a shift dy,dx of the fused map to score (repeat it; --roll=-1,-1)")
    ap.add_argument("--thresholds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    import cv2
    import scipy.io as sio
    import torch

    from evaluation.bsds import list_bsds_images, score_bsds
    from gan import load_edges

    torch.set_num_threads(max(1, a.threads))
    net, _ = load_edges(a.model, fold=True)
    root, r = Path(a.bsds), a.radius
    names = [q.stem for q in list_bsds_images(a.bsds, a.split)][:a.n]
    acc, fused = None, {}  # fused: each photo's fused map, scored again below when rolled
    for nm in names:
        img = cv2.cvtColor(cv2.imread(str(root / "images" / a.split / f"{nm}.jpg")),
                           cv2.COLOR_BGR2RGB).astype(np.float32) / 255.0
        gt = sio.loadmat(str(root / "groundTruth" / a.split / f"{nm}.mat"))["groundTruth"][0]
        b = np.mean([g[0, 0]["Boundaries"] for g in gt], 0).astype(np.float32)
        with torch.no_grad():
            outs = [torch.sigmoid(o)[0, 0].numpy() for o in net(torch.from_numpy(img).permute(2, 0, 1)[None])]
        fused[nm] = outs[-1]
        m = 2 * r + 2  # score away from the borders, where the rolls wrap
        scores = []
        for o in outs:
            o = o - o.mean()
            sc = np.zeros((2 * r + 1, 2 * r + 1))
            for dy in range(-r, r + 1):
                for dx in range(-r, r + 1):
                    sh = np.roll(b, (dy, dx), (0, 1))
                    sc[dy + r, dx + r] = float((o[m:-m, m:-m] * sh[m:-m, m:-m]).sum())
            scores.append(sc)
        acc = scores if acc is None else [x + y for x, y in zip(acc, scores)]
    sides = []
    for i, sc in enumerate(acc):
        dy, dx = np.unravel_index(int(sc.argmax()), sc.shape)
        label = "fused" if i == len(acc) - 1 else f"side {i} (stride {2 ** i})"
        sides.append({"map": label, "dy": int(dy) - r, "dx": int(dx) - r})
        print(f"{label:18s} best shift of the human boundaries: dy {int(dy) - r:+d} dx {int(dx) - r:+d}", flush=True)
    rolls = []
    for text in a.roll:
        dy, dx = (int(v) for v in text.split(","))
        with tempfile.TemporaryDirectory() as d:
            for nm, e in fused.items():
                e = np.roll(e, (dy, dx), (0, 1))
                cv2.imwrite(str(Path(d) / f"{nm}.png"), np.round(e * 255).astype(np.uint8))
            res = score_bsds(d, a.bsds, a.split, names=names, thresholds=a.thresholds, nproc=1)
        rolls.append({"dy": dy, "dx": dx, "ODS": res["ODS_f1"], "OIS": res["OIS_f1"], "AP": res["AP"]})
        print(f"fused map rolled by ({dy:+d}, {dx:+d}): ODS {res['ODS_f1']:.4f} OIS {res['OIS_f1']:.4f} "
              f"AP {res['AP']:.4f} ({a.split}, n={len(names)}, {a.thresholds} thr)", flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps({"model": a.model, "split": a.split, "names": names,
                                            "sides": sides, "rolls": rolls}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
