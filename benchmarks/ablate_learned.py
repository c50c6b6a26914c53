"""Ablation of the Stage B translator: with / without the synthetic pyvista data, the GAN loss
and the Stage A input maps, at the same (short) training budget.

    python benchmarks/ablate_learned.py --bsds ../shared/data/bsds500 --cufs ../shared/data/cufs_student \
        --synth data/synth --steps 600 --out runs/ablation [--eval-subset 20 --thresholds 15]

Each variant trains with the same seed, data order and step count as the full configuration
(differing in one switch), then is scored on BSDS500 *val* (``--eval-subset`` images,
``--thresholds`` thresholds: a subset protocol, labelled as such) and on the held-out CUFS pairs
(SSIM of the tone head's sketch). ``--only NAME`` reruns one variant; trained variants are
reused (delete the folder to retrain).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

VARIANTS = {
    "full": {},
    "no synthetic data": {"synth": None},
    "no GAN loss": {"w_gan": 0.0, "perceptual": "none"},
    "no Stage A maps": {"use_stage_a": False},
}


def main() -> None:
    from evaluation.bsds import run_bsds
    from evaluation.cufs import load_pairs, score_pairs
    from gan import Translator
    from gan import TrainConfig, train

    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--cufs", required=True)
    ap.add_argument("--synth", required=True)
    ap.add_argument("--steps", type=int, default=600)
    ap.add_argument("--out", default="runs/ablation")
    ap.add_argument("--eval-subset", type=int, default=20)
    ap.add_argument("--thresholds", type=int, default=15)
    ap.add_argument("--nproc", type=int, default=1)
    ap.add_argument("--only", default=None)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    base = dict(bsds=a.bsds, cufs=a.cufs, synth=a.synth, base=8, depth=4, crop=96, batch=8, steps=a.steps,
                threads=a.threads, val_every=a.steps, save_every=a.steps, seed=0)
    rows = {}
    pairs = load_pairs(a.cufs, "val")
    for name, over in VARIANTS.items():
        if a.only and name != a.only:
            continue
        run = Path(a.out) / name.replace(" ", "_")
        if not (run / "model.pt").exists():
            train(TrainConfig(**{**base, **over, "out": str(run)}), progress=False)
        model = str(run / "model.pt")
        r = run_bsds("learned", a.bsds, split="val", out_dir=run / "bsds", subset=a.eval_subset,
                     thresholds=a.thresholds, nproc=a.nproc, params={"model": model}, progress=False)
        tr = Translator(model)
        c = score_pairs({"tone": lambda im: 1.0 - tr(im)["tone"]}, pairs)["tone"]
        rows[name] = {"ODS": r["ODS_f1"], "OIS": r["OIS_f1"], "AP": r["AP"], "cufs_ssim": c["ssim"]}
        print(name, rows[name], flush=True)
    print(f"\nBSDS500 val, first {a.eval_subset} images, {a.thresholds} thresholds; CUFS: 18 held-out pairs; "
          f"{a.steps} training steps each\n")
    print("| variant | ODS | OIS | AP | CUFS SSIM |\n|---|---|---|---|---|")
    for n, r in rows.items():
        print(f"| {n} | {r['ODS']:.3f} | {r['OIS']:.3f} | {r['AP']:.3f} | {r['cufs_ssim']:.3f} |")
    Path(a.out).mkdir(parents=True, exist_ok=True)
    (Path(a.out) / "ablation.json").write_text(json.dumps({"args": vars(a), "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
