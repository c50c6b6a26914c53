"""BSDS500 for the outline network: the training photos with every annotator's boundary map
(:func:`load_bsds_train`; the renders of ``python -m gan.synth`` in the same form,
:func:`load_synth_edges`), and the boundary maps of val photos scored with pyEdgeEval
(:func:`write_val_maps`, :func:`score_maps`; ``python -m gan.eval_edges``)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .predict import predict_edges

__all__ = ["load_bsds_train", "load_synth_edges", "write_val_maps", "score_maps", "val_names"]


def _annotators(mat) -> list[np.ndarray]:
    from scipy.io import loadmat

    gt = loadmat(str(mat))["groundTruth"]
    return [gt[0, j]["Boundaries"][0, 0].astype(np.uint8) for j in range(gt.shape[1])]


def load_bsds_train(root, split: str = "train", limit: int | None = None):
    """[(photo uint8 (H, W, 3), list of annotator boundary maps uint8 {0, 1})] of a split."""
    import cv2

    root = Path(root)
    img_dir, gt_dir = root / "images" / split, root / "groundTruth" / split
    if not img_dir.is_dir() or not gt_dir.is_dir():
        raise FileNotFoundError(f"{root} is not a BSDS500 root: expected {img_dir} and {gt_dir}")
    out = []
    for p in sorted(img_dir.glob("*.jpg"))[:limit]:
        m = gt_dir / f"{p.stem}.mat"
        if m.exists():
            img = cv2.cvtColor(cv2.imread(str(p), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
            out.append((img, _annotators(m)))
    if not out:
        raise FileNotFoundError(f"no BSDS500 photos with ground truth in {img_dir}")
    return out


def load_synth_edges(root, limit: int | None = None):
    """The renders of ``python -m gan.synth`` (read by :func:`gan.synthetic_pairs`) as
    [(photo uint8 (H, W, 3), [boundary map uint8 {0, 1}])]: one exact "annotator"."""
    from ..datasets import synthetic_pairs

    return [(np.round(np.clip(q.photo, 0, 1) * 255).astype(np.uint8), [(q.outline > 0.5).astype(np.uint8)])
            for q in synthetic_pairs(root)[:limit]]


def write_val_maps(net, root, split: str, names, out_dir, *, scales=(1.0,)) -> float:
    """Fused maps of ``names`` (BSDS ``images/<split>/<name>.jpg``) as 8-bit PNGs in
    ``out_dir``; returns the mean seconds per photo. ``net``: one :class:`PiDiNet`, or a list of
    them whose maps are averaged (an ensemble, each at every one of ``scales``)."""
    import cv2

    nets = list(net) if isinstance(net, (list, tuple)) else [net]
    if not nets:
        raise ValueError("write_val_maps needs at least one network")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    was_training = [m.training for m in nets]
    for m in nets:
        m.eval()
    t0 = time.perf_counter()
    for n in names:
        img = cv2.cvtColor(cv2.imread(str(Path(root) / "images" / split / f"{n}.jpg")), cv2.COLOR_BGR2RGB)
        e = sum(predict_edges(m, img.astype(np.float32) / 255.0, scales=scales) for m in nets) / len(nets)
        cv2.imwrite(str(out_dir / f"{n}.png"), np.round(e * 255).astype(np.uint8))
    for m, t in zip(nets, was_training):
        m.train(t)
    return (time.perf_counter() - t0) / max(1, len(names))


def score_maps(pred_dir, root, split: str, names, *, thresholds: int, nproc: int = 1) -> dict:
    """pyEdgeEval ODS / OIS / AP (standard tolerance, thinning, NMS on the soft maps)."""
    try:
        from pyEdgeEval.evaluators.bsds import BSDS500Evaluator
    except ImportError as exc:
        raise ImportError("scoring needs pyEdgeEval: pip install 'sketchify[eval]'") from exc
    import logging

    logging.getLogger("pyEdgeEval").setLevel(logging.WARNING)
    ev = BSDS500Evaluator(dataset_root=str(root), pred_root=str(pred_dir), split="val")
    ev.split = split
    ev.set_sample_names([f"{split}/{n}" for n in names])
    ev.set_eval_params(scale=1.0, apply_thinning=True, apply_nms=True, max_dist=0.0075)
    res = ev.evaluate(thresholds=thresholds, nproc=nproc, save_dir=None, no_split_dir=True)
    return {"ODS": float(res["ODS_f1"]), "OIS": float(res["OIS_f1"]), "AP": float(res["AP"]),
            "n": len(names), "thresholds": thresholds}


def val_names(root, split: str = "val", n: int | None = None) -> list[str]:
    return sorted(p.stem for p in (Path(root) / "images" / split).glob("*.jpg")
                  if (Path(root) / "groundTruth" / split / f"{p.stem}.mat").exists())[:n]
