"""BSDS500 boundary benchmark: write a method's edge maps for a split, score them with pyEdgeEval.

Usage (full protocol on val, the numbers in docs/results.md)::

    python -m evaluation.bsds --method fdog --bsds ../shared/data/bsds500 --split val \
        --thresholds 99 --out results/bsds

The score is the standard one: ODS, OIS and AP over all annotators at the 0.0075
diagonal tolerance, with pyEdgeEval's morphological thinning, and its NMS (the structured
edges NMS) on soft maps.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from sketchcore import atomic_write_text

__all__ = ["write_edge_maps", "score_bsds", "run_bsds", "list_bsds_images"]


def list_bsds_images(root, split: str) -> list[Path]:
    root = Path(root)
    img_dir = root / "images" / split
    gt_dir = root / "groundTruth" / split
    if not img_dir.is_dir() or not gt_dir.is_dir():
        raise FileNotFoundError(
            f"{root} is not a BSDS500 root: expected {img_dir} and {gt_dir}"
        )
    imgs = sorted(p for p in img_dir.iterdir() if p.suffix.lower() in (".jpg", ".png"))
    return [p for p in imgs if (gt_dir / f"{p.stem}.mat").exists()]


def write_edge_maps(method: Callable[[np.ndarray], np.ndarray], images: Sequence[Path], out_dir,
                    *, progress: bool = True) -> float:
    """Run ``method`` on every image and write ``<stem>.png`` (uint8, brighter = edge).

    Returns the mean time per image in seconds (the method only, not the I/O).
    """
    from tqdm import tqdm

    from sketchcore import load_image, save_image

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    total = 0.0
    for p in tqdm(images, desc="edge maps", disable=not progress, file=sys.stderr):
        img = load_image(p)
        t0 = time.perf_counter()
        e = method(img)
        total += time.perf_counter() - t0
        e = np.clip(np.asarray(e, np.float32), 0, 1)
        if e.shape != img.shape[:2]:
            raise ValueError(f"method returned shape {e.shape} for image {img.shape[:2]}")
        save_image(out_dir / f"{p.stem}.png", e)
    return total / max(1, len(images))


def score_bsds(pred_dir, bsds_root, split: str, *, names: Sequence[str] | None = None,
               thresholds: int = 99, nproc: int = 2, nms: bool = True, save_dir=None) -> dict:
    """Score ``pred_dir/<name>.png`` against BSDS500 ground truth with pyEdgeEval.

    Returns a dict with ODS/OIS/AP and the per-threshold precision/recall curve.
    """
    try:
        from pyEdgeEval.evaluators.bsds import BSDS500Evaluator
    except ImportError as exc:
        raise ImportError("BSDS scoring needs pyEdgeEval: pip install 'sketchify[eval]'") from exc
    import logging

    logging.getLogger("pyEdgeEval").setLevel(logging.WARNING)
    if names is None:
        names = [p.stem for p in list_bsds_images(bsds_root, split)]
    # pyEdgeEval only admits "val"/"test"; the train split (for tuning) has the same layout
    ev = BSDS500Evaluator(dataset_root=str(bsds_root), pred_root=str(pred_dir), split="val")
    ev.split = split
    ev.set_sample_names([f"{split}/{n}" for n in names])
    ev.set_eval_params(scale=1.0, apply_thinning=True, apply_nms=nms, max_dist=0.0075)
    res = ev.evaluate(thresholds=thresholds, nproc=nproc, save_dir=save_dir, no_split_dir=True)
    return {k: float(v) for k, v in res.items()}


def run_bsds(method: str, bsds_root, *, split: str = "val", out_dir="results/bsds",
             subset: int | None = None, thresholds: int = 99, nproc: int = 2,
             params: dict | None = None, progress: bool = True) -> dict:
    """Write edge maps of ``method`` for a BSDS500 split and score them.

    Args:
        method: a name from :data:`evaluation.EDGE_METHODS`.
        bsds_root: folder with ``images/<split>`` and ``groundTruth/<split>``.
        subset: score only the first ``subset`` images (sorted by name); None = all.
        thresholds: number of evenly spaced thresholds (99 is the standard protocol).
        params: keyword overrides passed to the method.
    """
    from ._methods import edge_method

    fn = edge_method(method)
    params = dict(params or {})
    images = list_bsds_images(bsds_root, split)
    if subset is not None:
        images = images[:subset]
    out = Path(out_dir) / f"{method}_{split}"
    t_img = write_edge_maps(lambda im: fn(im, **params), images, out / "maps", progress=progress)
    t0 = time.perf_counter()
    res = score_bsds(out / "maps", bsds_root, split, names=[p.stem for p in images],
                     thresholds=thresholds, nproc=nproc, save_dir=str(out / "scores"))
    res.update(method=method, split=split, n_images=len(images), thresholds=thresholds,
               params=params, seconds_per_image=t_img, scoring_seconds=time.perf_counter() - t0)
    atomic_write_text(out / "summary.json", json.dumps(res, indent=2))
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m evaluation.bsds", description=__doc__.split("\n")[0])
    ap.add_argument("--method", required=True, nargs="+")
    ap.add_argument("--bsds", required=True, help="BSDS500 root (images/, groundTruth/)")
    ap.add_argument("--split", default="val", choices=["train", "val", "test"])
    ap.add_argument("--subset", type=int, default=None)
    ap.add_argument("--thresholds", type=int, default=99)
    ap.add_argument("--nproc", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default="results/bsds")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="method parameter override (repeatable)")
    a = ap.parse_args(argv)
    params = {}
    for kv in a.set:
        k, _, v = kv.partition("=")
        try:
            params[k] = json.loads(v)
        except json.JSONDecodeError:
            params[k] = v
    rows = []
    for m in a.method:
        r = run_bsds(m, a.bsds, split=a.split, out_dir=a.out, subset=a.subset,
                     thresholds=a.thresholds, nproc=a.nproc, params=params)
        rows.append(r)
        print(f"{m:8s} {a.split} n={r['n_images']} thr={a.thresholds}  ODS {r['ODS_f1']:.3f}  "
              f"OIS {r['OIS_f1']:.3f}  AP {r['AP']:.3f}  ({r['seconds_per_image']*1e3:.0f} ms/img, "
              f"scoring {r['scoring_seconds']:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
