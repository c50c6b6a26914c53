"""The grid behind learned-pencil's ``photo_detail``, ``line_weight`` and ``texture_strength``:
SSIM and Scoot to the artists' sketches of the CUFS *training* pairs (never the held-apart
ones), at full and half size, for every combination, beside the grey photo. The network runs
once per photo and detail value; each combination only recomposes the style's parts
(:func:`sketchify.style_parts`; the same composition as the style's raster).

    python benchmarks/tune_learned_pencil.py --cufs ../shared/data/cufs_student \\
        ../shared/data/cufs_more/ar ../shared/data/cufs_more/xm2vts \\
        --photo-detail 0.35 0.5 --line-weight 0.25 0.35 --texture-strength 0.65 0.75
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cufs", nargs="+", required=True)
    ap.add_argument("--photo-detail", nargs="+", type=float, default=[0.35, 0.5])
    ap.add_argument("--line-weight", nargs="+", type=float, default=[0.25, 0.35])
    ap.add_argument("--texture-strength", nargs="+", type=float, default=[0.65, 0.75])
    ap.add_argument("--scales", nargs="+", type=float, default=[1.0, 0.5])
    ap.add_argument("--limit", type=int, default=None, help="only the first N training pairs of each subset")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args(argv)

    import numpy as np
    import torch

    import sketchify
    from evaluation.cufs import load_pairs, ssim
    from evaluation.scoot import scoot
    from filters import graphite
    from sketchcore.checks import as_gray

    torch.set_num_threads(a.threads)
    base = dict(sketchify.get_style("learned-pencil").params)
    tw = base["tone_weight"]
    grid = list(itertools.product(a.photo_detail, a.line_weight, a.texture_strength))
    res = {}
    for root in a.cufs:
        for sc in a.scales:
            key = f"{Path(root).name}@{sc:g}"
            acc = {}
            for _, photo, sk in load_pairs(root, "train", scale=sc)[: a.limit]:
                rows = {"gray photo": as_gray(photo)}
                for d in a.photo_detail:  # the style's own parts: lines at full ink, tone x tone_weight
                    _, lines, tone = sketchify.style_parts(photo, "learned-pencil", {**base, "photo_detail": d})
                    t = tone / tw
                    for dd, k, m in grid:
                        if dd == d:
                            tex = (1 - m) * t + m * graphite(t)
                            rows[f"detail {d:g}, lines {k:g}, texture {m:g}"] = (1 - k * lines) * (1 - tw * tex)
                for name, r in rows.items():
                    r = np.clip(r, 0, 1).astype(np.float32)
                    acc.setdefault(name, []).append((ssim(r, sk), scoot(r, sk, allow_constant=True)))
            res[key] = {n: np.mean(v, 0) for n, v in acc.items()}
            print(key, file=sys.stderr, flush=True)
    keys = list(res)
    for i, metric in enumerate(("ssim", "scoot")):
        print(f"\n{metric} (CUFS training pairs)\n| combination | " + " | ".join(keys) + " |\n|---|" + "---|" * len(keys))
        for n in res[keys[0]]:
            print(f"| {n} | " + " | ".join(f"{res[k][n][i]:.3f}" for k in keys) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
