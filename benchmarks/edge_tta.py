"""Test-time variants of an outline network's map on a few BSDS500 photos: scale sets,
averaging with the map of the mirrored photo (flip), and photos turned sideways (rot90).

    python benchmarks/edge_tta.py --model checkpoints/edges_v2_dense/last.pt --bsds path/to/BSDS500 \
        --split val --n 10 --thresholds 5 --scales 1 0.5,1,1.5 --flip
    python benchmarks/edge_tta.py --model checkpoints/edges_v2_dense/last.pt --bsds path/to/BSDS500 \
        --split train --n 10 --thresholds 5 --scales 1 0.5,1,1.5 0.75,1,1.25 0.5,0.75,1,1.25,1.5 0.75,1,1.5,2

    python benchmarks/edge_tta.py --model gan/weights/edges.pt --bsds path/to/BSDS500 \
        --split val --n 10 --thresholds 5 --scales 1 --rot90 0 1 2

``--rot90 K`` turns each photo by K quarter turns (counter-clockwise) before the network and
turns the map back before scoring: how the network does on a photo shot sideways or upside
down (the human boundaries are the same, so the scores are comparable with K = 0).

Prints one line of ODS / OIS / AP (``evaluation.bsds.score_bsds``: pyEdgeEval with NMS, as ``python -m gan.eval_edges``) per
variant; a subset protocol for choosing a variant, not the number to report.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import tempfile
from pathlib import Path

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--split", default="val")
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--thresholds", type=int, default=5)
    ap.add_argument("--scales", nargs="+", default=["1", "0.5,1,1.5"], help="scale sets, e.g. 0.5,1,1.5")
    ap.add_argument("--flip", action="store_true", help="also score each set averaged with the mirrored photo")
    ap.add_argument("--rot90", type=int, nargs="+", default=[0],
                    help="quarter turns of the photo before the network (the map is turned back)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    import cv2
    import torch

    from evaluation.bsds import list_bsds_images, score_bsds
    from gan import load_edges, predict_edges

    torch.set_num_threads(max(1, a.threads))
    net, _ = load_edges(a.model, fold=True)
    names = [q.stem for q in list_bsds_images(a.bsds, a.split)][:a.n]
    sets = [tuple(float(v) for v in s.split(",")) for s in a.scales]
    rows = []
    with tempfile.TemporaryDirectory() as tmp, torch.no_grad():
        for sc, k in itertools.product(sets, a.rot90):
            for flip in ((False, True) if a.flip else (False,)):
                d = Path(tmp) / f"{','.join(map(str, sc))}{'_flip' if flip else ''}_rot{k}"
                d.mkdir()
                for nm in names:
                    img = cv2.cvtColor(cv2.imread(str(Path(a.bsds) / "images" / a.split / f"{nm}.jpg")),
                                       cv2.COLOR_BGR2RGB).astype(np.float32) / 255.0
                    img = np.ascontiguousarray(np.rot90(img, k))
                    e = predict_edges(net, img, sc)
                    if flip:
                        e = (e + predict_edges(net, np.ascontiguousarray(img[:, ::-1]), sc)[:, ::-1]) / 2
                    e = np.ascontiguousarray(np.rot90(e, -k))
                    cv2.imwrite(str(d / f"{nm}.png"), np.round(e * 255).astype(np.uint8))
                res = score_bsds(d, a.bsds, a.split, names=names, thresholds=a.thresholds, nproc=1)
                r = {"ODS": res["ODS_f1"], "OIS": res["OIS_f1"], "AP": res["AP"], "n": len(names)}
                rows.append({"scales": list(sc), "flip": flip, "rot90": k, **r})
                print(f"scales {','.join(map(str, sc)):22s} flip {str(flip):5s} rot90 {k}  ODS {r['ODS']:.3f}  "
                      f"OIS {r['OIS']:.3f}  AP {r['AP']:.3f}  ({a.split}, n={r['n']}, {a.thresholds} thr)", flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps({"model": a.model, "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
