"""Painting precision: constant against cosine learning rate (painting.PaintParams.lr_schedule).

    OMP_NUM_THREADS=1 python benchmarks/sweep_paint_schedule.py --bsds path/to/BSDS500 --photos 0 7 15

Paints BSDS500 val photos (by index in sorted order) with 300 strokes, 300 steps at 128 px for
each (brush, schedule) and prints one JSON line per setting: L1 per photo, mean, s per painting.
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
    ap.add_argument("--photos", type=int, nargs="+", default=[0, 7, 15])
    ap.add_argument("--settings", nargs="+", default=["medium:constant", "coarse:constant", "coarse:cosine"],
                    help="brush:schedule pairs")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    import torch

    import painting
    from sketchcore.io import load_image

    torch.set_num_threads(a.threads)
    files = sorted((Path(a.bsds) / "images" / "val").glob("*.jpg"))
    for setting in a.settings:
        brush, schedule = setting.split(":")
        l1s, ts = [], []
        for i in a.photos:
            pp = painting.PaintParams(strokes=300, brush=brush, lr_schedule=schedule)
            t = time.perf_counter()
            _, info = painting.paint_optimize(load_image(files[i]), pp)
            ts.append(time.perf_counter() - t)
            l1s.append(info["l1"])
        print(json.dumps({"brush": brush, "schedule": schedule, "l1": [round(x, 4) for x in l1s],
                          "mean": round(float(np.mean(l1s)), 4), "s": round(float(np.mean(ts)), 1)}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
