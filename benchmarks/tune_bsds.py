"""Quick BSDS tuning on a subset of the *train* split with few thresholds.

    python benchmarks/tune_bsds.py --bsds ../shared/data/bsds500 --method fdog \
        --grid '{"pre_sigma": [1, 2], "sigma_c": [1, 1.5]}' --subset 8 --thresholds 15

Prints ODS/OIS/AP per parameter combination. Use it to choose defaults; report the full
protocol on val (evaluation.bsds) as the result.
"""

from __future__ import annotations

import argparse
import itertools
import json
import tempfile

from evaluation.bsds import list_bsds_images, score_bsds, write_edge_maps
from evaluation import edge_method


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--method", required=True)
    ap.add_argument("--grid", default="{}")
    ap.add_argument("--split", default="train")
    ap.add_argument("--subset", type=int, default=8)
    ap.add_argument("--stride", type=int, default=20, help="take every n-th image")
    ap.add_argument("--thresholds", type=int, default=15)
    ap.add_argument("--nproc", type=int, default=2)
    a = ap.parse_args()
    grid = json.loads(a.grid)
    images = list_bsds_images(a.bsds, a.split)[:: a.stride][: a.subset]
    fn = edge_method(a.method)
    keys = list(grid)
    for combo in itertools.product(*(grid[k] for k in keys)) if keys else [()]:
        params = dict(zip(keys, combo))
        with tempfile.TemporaryDirectory() as d:
            t = write_edge_maps(lambda im: fn(im, **params), images, d, progress=False)
            r = score_bsds(d, a.bsds, a.split, names=[p.stem for p in images],
                           thresholds=a.thresholds, nproc=a.nproc)
        print(f"{a.method} {json.dumps(params)}  ODS {r['ODS_f1']:.3f} OIS {r['OIS_f1']:.3f} "
              f"AP {r['AP']:.3f}  {t*1e3:.0f} ms/img", flush=True)


if __name__ == "__main__":
    main()
