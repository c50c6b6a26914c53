"""Stage B v2 decision: should the tone head share the outline network's encoder?

    OMP_NUM_THREADS=1 python benchmarks/tone_shared_encoder.py --cufs path/to/cufs_student \
        --edges gan/weights/edges.pt --steps 1500 --out docs/bench/tone_shared_encoder.json

Trains a :class:`gan.ToneDecoder` (a small U-Net decoder) on the *frozen* stage features of an
outline checkpoint (``python -m gan.train_tone``, into a temporary file unless ``--keep PATH``)
and scores it on the 18 CUFS pairs held apart exactly as ``python -m evaluation.cufs`` does
(SSIM and edge F of the drawing against the artist's), beside the v1 translator's tone head (a
separate 0.49 M-parameter U-Net, ``gan/weights/learned.pt``), with the time per photo of each.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cufs", required=True)
    ap.add_argument("--edges", default=str(Path(__file__).resolve().parents[1] / "gan" / "weights" / "edges.pt"))
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--width", type=int, default=24)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--keep", default=None, help="write the checkpoint with the tone head here")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    import gan
    from evaluation.cufs import load_pairs, score_pairs

    with tempfile.TemporaryDirectory() as tmp:
        out = a.keep or str(Path(tmp) / "edges_tone.pt")
        cfg = gan.ToneTrainConfig(cufs=a.cufs, edges=a.edges, out=out, steps=a.steps, width=a.width,
                                  seed=a.seed, threads=a.threads)
        run = gan.train_tone(cfg)
        det = gan.EdgeDetector(out)
        methods = {"shared encoder + tone decoder": lambda im: 1.0 - det.sketch(im)[1],
                   "v1 translator tone head (shipped)": lambda im: 1.0 - gan.cached_translator(None)(im)["tone"]}
        res = score_pairs(methods, load_pairs(a.cufs, "val"))
    n_par = sum(p.numel() for p in det.net.tone_head.parameters())
    rec = {"edges": a.edges, "decoder_parameters": n_par, "steps": a.steps, "seed": a.seed, "threads": a.threads,
           "train_seconds": run["train_seconds"], "final_train_l1": round(run["last_l1"], 4),
           "held_apart": {k: {kk: round(vv, 4) for kk, vv in v.items()} for k, v in res.items()}}
    print(json.dumps(rec, indent=1), flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(rec, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
