"""``python -m gan.eval_edges``: score an outline-network checkpoint on BSDS500 (pyEdgeEval).

    python -m gan.eval_edges --model gan/weights/edges.pt --bsds ../shared/data/bsds500 \
        --split val --thresholds 15 --nproc 2 --out results/edges_val

Writes the fused maps (``--scales 0.5 1 1.5`` averages several scales) into ``OUT/maps`` and
the scores into ``OUT/summary.json``; prints the summary. Several ``--model`` checkpoints are
averaged (an ensemble; each at every scale).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m gan.eval_edges", description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True, nargs="+",
                    help="checkpoint of save_edges or python -m gan.train_edges (several: their maps are averaged)")
    ap.add_argument("--bsds", required=True, help="BSDS500 root")
    ap.add_argument("--split", default="val")
    ap.add_argument("--n", type=int, default=None, help="only the first N photos (default all)")
    ap.add_argument("--thresholds", type=int, default=15)
    ap.add_argument("--nproc", type=int, default=2)
    ap.add_argument("--scales", type=float, nargs="+", default=[1.0])
    ap.add_argument("--threads", type=int, default=2, help="torch threads for the maps")
    ap.add_argument("--out", default="results/edges_val")
    a = ap.parse_args(argv)
    import torch

    from .edges.bsds import score_maps, val_names, write_val_maps
    from .edges.checkpoint import load_edges

    torch.set_num_threads(max(1, a.threads))
    loaded = [load_edges(m, fold=True) for m in a.model]
    nets, meta = [n for n, _ in loaded], loaded[0][1]
    names = val_names(a.bsds, a.split, a.n)
    out = Path(a.out)
    t_img = write_val_maps(nets, a.bsds, a.split, names, out / "maps", scales=tuple(a.scales))
    t0 = time.perf_counter()
    res = score_maps(out / "maps", a.bsds, a.split, names, thresholds=a.thresholds, nproc=a.nproc)
    one = len(a.model) == 1
    res.update(model=a.model[0] if one else a.model, split=a.split, scales=a.scales, seconds_per_image=t_img,
               scoring_seconds=time.perf_counter() - t0,
               step=meta.get("step") if one else [m.get("step") for _, m in loaded])
    (out / "summary.json").write_text(json.dumps(res, indent=2) + "\n")
    print(json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
