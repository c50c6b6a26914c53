"""Training the Stage B v2 outline network (:class:`gan.PiDiNet`) on BSDS500: resumable, seeded.

Usage (the run behind ``gan/weights/edges_v2*``; see the model card)::

    python -m gan.train_edges --bsds ../shared/data/bsds500 --out checkpoints/edges_v2 \
        --steps 60000 --threads 1

Run it again with the same ``--out`` to resume from ``last.pt`` (model, optimiser, step, random
state); ``--steps`` may be raised to go on. Every ``--eval-every`` steps the fused map of the
first ``--val-n`` val photos is scored with pyEdgeEval (``--val-thresholds`` thresholds, NMS)
and written to ``log.jsonl``; ``best.pt`` keeps the best val ODS.

Recipe (HED / RCF / PiDiNet, sized for a CPU):

* data: BSDS500 train photos; the target is the fraction of annotators who drew a boundary;
  augmentation: scale 0.5-1.5 (per-annotator maps resized, then averaged, so thin lines survive
  down-scaling), 16 rotations (nearest-neighbour labels; the area outside the photo ignored),
  flips, random crops of ``--crop`` px;
* loss on every side output and the fused map: RCF's annotator-consensus weighted BCE (pixels
  drawn by >= ``eta`` of the annotators are edges, pixels nobody drew are non-edges, pixels in
  between are ignored), plus ``w_dice`` x the Dice loss of Deng et al. 2018 on the fused map
  (crisp, thin maps before any NMS);
* AdamW, linear warm-up then cosine decay to ``lr_min`` at ``--steps``; ``--cycle-start S``
  restarts the schedule (warm-up, then cosine from step S to ``--steps``) when a run is resumed;
* ``--init CKPT`` starts a new run from a trained outline network grown to this run's
  ``--width`` / ``--conv`` / ``--stages`` (:func:`gan.grow_pidinet`: the same function, more
  capacity; ``--stages 5`` adds a stride-16 stage for more context), so a converged small
  network goes on learning instead of starting again;
* ``--teacher CKPT`` adds self-distillation from a multi-scale teacher: the teacher's fused map,
  averaged over ``--teacher-scales`` (multi-scale inference, slower but better), is computed once
  per training photo (cached in ``OUT/teacher_maps.npz``), goes through the same augmentation
  as the photo, and the student's fused map is pulled towards it by a class-balanced soft BCE
  (``--w-teacher``), beside the human targets. The aim: the multi-scale map's quality at the
  single-scale network's cost (Hinton et al. 2015; Furlanello et al. 2018, born-again networks).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from ._edgenet import PiDiNet, count_parameters, predict_edges

__all__ = ["EdgeTrainConfig", "consensus_bce", "dice_loss", "edge_loss", "train_edges",
           "load_bsds_train", "load_synth_edges", "mixed_batch", "EdgeAugmenter", "predict_edges"]


@dataclass
class EdgeTrainConfig:
    """Everything the run depends on (saved inside every checkpoint and as config.json)."""

    bsds: str = ""
    out: str = "checkpoints/edges_v2"
    split: str = "train"
    width: int = 20
    dil: int = 8
    conv: str = "depthwise"
    stages: int = 4
    crop: int = 256
    batch: int = 4
    steps: int = 60000
    lr: float = 2e-3
    lr_min: float = 1e-5
    warmup: int = 300
    weight_decay: float = 1e-4
    eta: float = 0.3
    w_dice: float = 1.0
    w_side: float = 0.5
    scale_min: float = 0.5
    scale_max: float = 1.5
    rotations: int = 16
    seed: int = 0
    threads: int = 1
    save_every: int = 200
    eval_every: int = 1000
    val_n: int = 10
    val_thresholds: int = 5
    limit: int | None = None
    cycle_start: int = 0
    init: str = ""
    init_noise: float = 0.0
    teacher: str = ""
    teacher_scales: str = "0.5,1,1.5"
    w_teacher: float = 1.0
    synth: str = ""
    synth_frac: float = 0.25

    def __post_init__(self):
        if self.stages not in (4, 5):
            raise ValueError(f"stages must be 4 or 5, got {self.stages!r}")
        if not (math.isfinite(self.synth_frac) and 0 <= self.synth_frac <= 1):
            raise ValueError(f"synth_frac must be in [0, 1], got {self.synth_frac!r}")
        if self.synth and self.teacher:
            raise ValueError("--synth and --teacher do not combine: the teacher maps cover BSDS photos only")
        if self.teacher:
            sc = _parse_scales(self.teacher_scales)
            if not sc:
                raise ValueError(f"teacher_scales must list scales such as '0.5,1,1.5', got {self.teacher_scales!r}")
        if not (math.isfinite(self.w_teacher) and self.w_teacher >= 0):
            raise ValueError(f"w_teacher must be >= 0, got {self.w_teacher!r}")


def _parse_scales(text: str) -> tuple[float, ...]:
    """'0.5,1,1.5' -> (0.5, 1.0, 1.5); each in [0.1, 4]."""
    try:
        sc = tuple(float(t) for t in str(text).replace(" ", ",").split(",") if t)
    except ValueError:
        raise ValueError(f"teacher_scales must be numbers such as '0.5,1,1.5', got {text!r}") from None
    bad = [v for v in sc if not (0.1 <= v <= 4)]
    if bad:
        raise ValueError(f"teacher scales must be in [0.1, 4], got {bad}")
    return sc


def consensus_bce(logit: torch.Tensor, target: torch.Tensor, *, eta: float = 0.3,
                  valid: torch.Tensor | None = None) -> torch.Tensor:
    """RCF's annotator-consensus weighted BCE, as a weighted mean over the batch.

    ``target`` (B, 1, H, W) in [0, 1] is the fraction of annotators; ``target >= eta`` is an
    edge, ``target == 0`` a non-edge, anything in between (and ``valid == 0``) weighs nothing.
    Edges weigh |neg| / |all|, non-edges 1.1 |pos| / |all| (per image).
    """
    pos = (target >= eta).float()
    neg = (target <= 0).float()
    if valid is not None:
        pos, neg = pos * valid, neg * valid
    n_pos = pos.sum(dim=(1, 2, 3), keepdim=True)
    n_neg = neg.sum(dim=(1, 2, 3), keepdim=True)
    tot = (n_pos + n_neg).clamp(min=1.0)
    w = pos * (n_neg / tot) + neg * (1.1 * n_pos / tot)
    loss = F.binary_cross_entropy_with_logits(logit, pos, weight=w, reduction="sum")
    return loss / w.sum().clamp(min=1e-6)


def dice_loss(logit: torch.Tensor, target: torch.Tensor, *, eta: float = 0.3,
              valid: torch.Tensor | None = None) -> torch.Tensor:
    """Dice loss of Deng et al. 2018 (1 - 2 sum(pq) / (sum p^2 + sum q^2)), per image, mean;
    ignored pixels (consensus below ``eta`` but above 0, or ``valid == 0``) are left out."""
    p = torch.sigmoid(logit)
    q = (target >= eta).float()
    keep = ((target >= eta) | (target <= 0)).float()
    if valid is not None:
        keep = keep * valid
    p, q = p * keep, q * keep
    num = 2 * (p * q).sum(dim=(1, 2, 3))
    den = (p * p).sum(dim=(1, 2, 3)) + (q * q).sum(dim=(1, 2, 3))
    return (1 - num / den.clamp(min=1e-6)).mean()


def soft_bce(logit: torch.Tensor, soft: torch.Tensor, valid: torch.Tensor | None = None) -> torch.Tensor:
    """Class-balanced BCE against a soft target in [0, 1] (a teacher's boundary probability):
    the soft counterpart of :func:`consensus_bce`. Each pixel counts ``soft`` as an edge and
    ``1 - soft`` as a non-edge; edges weigh |neg| / |all| and non-edges |pos| / |all| per image,
    so the rare boundary pixels are not drowned by the background. ``valid == 0`` weighs nothing."""
    v = torch.ones_like(soft) if valid is None else valid
    n_pos = (soft * v).sum(dim=(1, 2, 3), keepdim=True)
    n_neg = ((1 - soft) * v).sum(dim=(1, 2, 3), keepdim=True)
    tot = (n_pos + n_neg).clamp(min=1.0)
    wp, wn = n_neg / tot, n_pos / tot
    lp, ln = F.logsigmoid(logit), F.logsigmoid(-logit)
    per = -(wp * soft * lp + wn * (1 - soft) * ln) * v
    norm = ((wp * soft + wn * (1 - soft)) * v).sum()
    return per.sum() / norm.clamp(min=1e-6)


def edge_loss(outs: list[torch.Tensor], target: torch.Tensor, valid: torch.Tensor, cfg,
              teacher: torch.Tensor | None = None) -> dict:
    """Deep supervision: consensus BCE on every output (sides weighted ``w_side``), Dice on the
    fused map (the last); with a ``teacher`` map (B, 1, H, W) in [0, 1], ``w_teacher`` x
    :func:`soft_bce` of the fused map against it."""
    sides = sum(consensus_bce(o, target, eta=cfg.eta, valid=valid) for o in outs[:-1])
    fused = consensus_bce(outs[-1], target, eta=cfg.eta, valid=valid)
    dice = dice_loss(outs[-1], target, eta=cfg.eta, valid=valid)
    total = cfg.w_side * sides + fused + cfg.w_dice * dice
    out = {"bce_fused": fused.detach(), "bce_sides": sides.detach(), "dice": dice.detach()}
    if teacher is not None:
        kd = soft_bce(outs[-1], teacher, valid)
        total = total + cfg.w_teacher * kd
        out["distill"] = kd.detach()
    return {"loss": total, **out}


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
    from ._data import synthetic_pairs

    return [(np.round(np.clip(q.photo, 0, 1) * 255).astype(np.uint8), [(q.outline > 0.5).astype(np.uint8)])
            for q in synthetic_pairs(root)[:limit]]


def mixed_batch(augs, fracs, n: int, rng: np.random.Generator):
    """A batch of ``n`` crops drawn from several augmenters: ``fracs[i]`` is the chance that a
    crop comes from ``augs[i]`` (the counts are one multinomial draw); (photos, consensus,
    valid), concatenated in the augmenters' order."""
    counts = rng.multinomial(n, np.asarray(fracs, float) / np.sum(fracs))
    parts = [a.batch(int(m), rng) for a, m in zip(augs, counts) if m]
    return tuple(torch.cat([p[i] for p in parts]) for i in range(3))


class EdgeAugmenter:
    """HED-style augmentation of (photo, annotator maps) into (photo, consensus, valid) crops.

    Scales are drawn from ``n_scales`` fixed levels in [scale_min, scale_max], precomputed
    once: each annotator's map is resized by area and kept where > 0 before averaging, so that
    a boundary survives down-scaling as a line.
    """

    def __init__(self, data, *, crop: int, scale_min: float, scale_max: float, rotations: int,
                 n_scales: int = 5, teachers=None):
        import cv2

        self.crop, self.rotations = crop, rotations
        self.levels = np.linspace(scale_min, scale_max, n_scales)
        if teachers is not None and len(teachers) != len(data):
            raise ValueError(f"{len(teachers)} teacher maps for {len(data)} photos")
        self.teachers = None if teachers is None else []  # per photo, per level: uint8 0..255
        self.items = []  # per photo, per level: (photo uint8, consensus uint8 0..255)
        for i, (img, anns) in enumerate(data):
            if teachers is not None:
                if teachers[i].shape != img.shape[:2]:
                    raise ValueError(f"teacher map {i} is {teachers[i].shape}, its photo {img.shape[:2]}")
                tk = np.asarray(teachers[i], np.float32)
                self.teachers.append([])
            per = []
            for s in self.levels:
                h, w = img.shape[:2]
                size = (max(8, round(w * s)), max(8, round(h * s)))
                interp = cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR
                im = cv2.resize(img, size, interpolation=interp)
                if teachers is not None:  # a soft map: resized like the photo
                    self.teachers[-1].append(np.round(255 * np.clip(cv2.resize(tk, size, interpolation=interp),
                                                                    0, 1)).astype(np.uint8))
                if s < 1:
                    bs = [(cv2.resize(a.astype(np.float32), size, interpolation=cv2.INTER_AREA) > 0)
                          for a in anns]
                else:
                    bs = [cv2.resize(a, size, interpolation=cv2.INTER_NEAREST) > 0 for a in anns]
                cons = np.mean(bs, 0)
                per.append((im, np.round(cons * 255).astype(np.uint8)))
            self.items.append(per)

    def sample(self, rng: np.random.Generator):
        import cv2

        c = self.crop
        i = rng.integers(len(self.items))
        per = self.items[i]
        j = rng.integers(len(per))
        im, lab = per[j]
        h, w = lab.shape
        angle = 360.0 * rng.integers(self.rotations) / self.rotations
        # rotate about a random centre, straight into a crop x crop window
        cx, cy = rng.uniform(0, w), rng.uniform(0, h)
        if angle % 90 == 0:
            cx, cy = rng.uniform(min(c / 2, w / 2), max(w - c / 2, w / 2)), rng.uniform(min(c / 2, h / 2), max(h - c / 2, h / 2))
        m = cv2.getRotationMatrix2D((cx, cy), angle, 1.0)
        m[0, 2] += c / 2 - cx
        m[1, 2] += c / 2 - cy
        photo = cv2.warpAffine(im, m, (c, c), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)
        cons = cv2.warpAffine(lab, m, (c, c), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                              borderValue=0)
        valid = cv2.warpAffine(np.ones_like(lab), m, (c, c), flags=cv2.INTER_NEAREST,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        out = [photo, cons, valid]
        if self.teachers is not None:  # the same warp as the photo (a soft map: bilinear)
            out.append(cv2.warpAffine(self.teachers[i][j], m, (c, c), flags=cv2.INTER_LINEAR,
                                      borderMode=cv2.BORDER_REFLECT_101))
        if rng.random() < 0.5:
            out = [a[:, ::-1] for a in out]
        return tuple(np.ascontiguousarray(a) for a in out)

    def batch(self, n: int, rng: np.random.Generator):
        """(photos (n, 3, c, c), consensus, valid) float tensors, and the teacher maps (n, 1, c,
        c) in [0, 1] when the augmenter has them."""
        cols = list(zip(*(self.sample(rng) for _ in range(n))))
        x = torch.from_numpy(np.stack(cols[0])).permute(0, 3, 1, 2).float() / 255.0
        t = torch.from_numpy(np.stack(cols[1]))[:, None].float() / 255.0
        v = torch.from_numpy(np.stack(cols[2]))[:, None].float()
        if self.teachers is None:
            return x, t, v
        return x, t, v, torch.from_numpy(np.stack(cols[3]))[:, None].float() / 255.0


def _lr_at(cfg: EdgeTrainConfig, step: int) -> float:
    """Linear warm-up over ``warmup`` steps from ``cycle_start``, then cosine to ``lr_min`` at
    ``steps``. ``cycle_start`` > 0 is a warm restart (SGDR) of a resumed run."""
    s = step - cfg.cycle_start
    if s < cfg.warmup:
        return cfg.lr * (max(s, 0) + 1) / cfg.warmup
    t = min(1.0, (s - cfg.warmup) / max(1, cfg.steps - cfg.cycle_start - cfg.warmup))
    return cfg.lr_min + 0.5 * (cfg.lr - cfg.lr_min) * (1 + math.cos(math.pi * t))


def _save(path: Path, blob: dict) -> None:
    from sketchcore import atomic_write

    atomic_write(path, lambda f: torch.save(blob, f))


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


def validate(net: PiDiNet, cfg: EdgeTrainConfig, out: Path, step: int) -> dict:
    """pyEdgeEval ODS/OIS/AP of the fused map on the first ``val_n`` val photos."""
    names = val_names(cfg.bsds, "val", cfg.val_n)
    t_inf = write_val_maps(net, cfg.bsds, "val", names, out / "val_maps")
    try:
        res = score_maps(out / "val_maps", cfg.bsds, "val", names, thresholds=cfg.val_thresholds)
    except ImportError as exc:
        return {"val_error": str(exc)}
    return {"val_ODS": res["ODS"], "val_OIS": res["OIS"], "val_AP": res["AP"],
            "val_n": len(names), "val_thresholds": cfg.val_thresholds, "s_per_val_image": t_inf}


def teacher_maps(cfg: EdgeTrainConfig, data, out: Path) -> list[np.ndarray]:
    """The teacher's multi-scale fused map of every training photo (float32 (H, W) in [0, 1]),
    cached in ``out/teacher_maps.npz`` together with the teacher's path and scales (recomputed
    when they or the photos change)."""
    from ._edgenet import load_edges

    scales = _parse_scales(cfg.teacher_scales)
    key = json.dumps({"teacher": str(Path(cfg.teacher).resolve()), "scales": scales,
                      "n": len(data), "shapes": [list(d[0].shape[:2]) for d in data]})
    cache = out / "teacher_maps.npz"
    if cache.exists():
        with np.load(cache) as z:
            if str(z["key"]) == key:
                return [z[f"m{i}"].astype(np.float32) / 255.0 for i in range(len(data))]
    net, _ = load_edges(cfg.teacher)
    t0 = time.perf_counter()
    maps = [predict_edges(net, img.astype(np.float32) / 255.0, scales=scales) for img, _ in data]
    print(f"teacher maps of {len(data)} photos at scales {scales}: {time.perf_counter() - t0:.0f} s", flush=True)
    from sketchcore import atomic_write

    q = {f"m{i}": np.round(np.clip(m, 0, 1) * 255).astype(np.uint8) for i, m in enumerate(maps)}
    atomic_write(cache, lambda f: np.savez_compressed(f, key=np.array(key), **q))
    return [q[f"m{i}"].astype(np.float32) / 255.0 for i in range(len(data))]


def _grown_start(cfg: EdgeTrainConfig) -> PiDiNet:
    """The network of ``cfg.init`` (a trained outline checkpoint) grown to ``cfg.width`` and
    ``cfg.conv`` by :func:`gan.grow_pidinet`: a new run that starts from its function."""
    from ._edgenet import _LAYOUT, grow_pidinet, load_edges

    small, _ = load_edges(cfg.init, fold=False)
    if small.dil != cfg.dil or small.layout != _LAYOUT:
        raise ValueError(f"--init {cfg.init}: its context width (dil={small.dil}) or layout differs from this run's")
    net = grow_pidinet(small, width=cfg.width, conv=cfg.conv, noise=cfg.init_noise, seed=cfg.seed)
    if cfg.stages > net.stages:
        net = grow_pidinet(net, stages=cfg.stages, seed=cfg.seed)
    print(f"started from {cfg.init} ({count_parameters(small)} parameters, width {small.width}, "
          f"{small.conv}, {small.stages} stages) grown to width {cfg.width}, {cfg.conv}, {net.stages} stages "
          f"({count_parameters(net)} parameters)", flush=True)
    return net.train()


def train_edges(cfg: EdgeTrainConfig, *, progress: bool = True) -> dict:
    """Train (or resume) and return the last log record."""
    torch.set_num_threads(max(1, cfg.threads))
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    last = out / "last.pt"
    torch.manual_seed(cfg.seed)  # kaiming init of the PDC weights draws from the default generator
    net = _grown_start(cfg) if cfg.init and not last.exists() else PiDiNet(cfg.width, cfg.dil, conv=cfg.conv,
                                                                               stages=cfg.stages)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    rng = np.random.default_rng(cfg.seed)
    step, best = 0, -1.0
    if last.exists():
        blob = torch.load(last, map_location="cpu", weights_only=False)
        net.load_state_dict(blob["model"])
        opt.load_state_dict(blob["opt"])
        step, best = blob["step"], blob.get("best", -1.0)
        rng.bit_generator.state = blob["rng"]
        print(f"resumed from {last} at step {step} (best val ODS {best:.4f})", flush=True)
    (out / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2))
    data = load_bsds_train(cfg.bsds, cfg.split, cfg.limit)
    teachers = teacher_maps(cfg, data, out) if cfg.teacher else None
    aug = EdgeAugmenter(data, crop=cfg.crop, scale_min=cfg.scale_min, scale_max=cfg.scale_max,
                        rotations=cfg.rotations, teachers=teachers)
    saug = None
    if cfg.synth and cfg.synth_frac > 0:
        sdata = load_synth_edges(cfg.synth)
        saug = EdgeAugmenter(sdata, crop=cfg.crop, scale_min=cfg.scale_min, scale_max=cfg.scale_max,
                             rotations=cfg.rotations)
        print(f"{len(sdata)} synthetic renders from {cfg.synth}, {cfg.synth_frac:.0%} of the crops", flush=True)
    print(f"{len(data)} photos, {count_parameters(net)} parameters", flush=True)
    log = open(out / "log.jsonl", "a")
    net.train()
    t0, seen, acc = time.perf_counter(), 0, {}
    rec: dict = {}

    def checkpoint(path):
        _save(path, {"format": "sketchify-edges-train", "model": net.state_dict(), "opt": opt.state_dict(),
                     "step": step, "best": best, "rng": rng.bit_generator.state,
                     "config": dataclasses.asdict(cfg)})

    while step < cfg.steps:
        for g in opt.param_groups:
            g["lr"] = _lr_at(cfg, step)
        if saug is None:
            x, t, v, *k = aug.batch(cfg.batch, rng)
        else:  # no teacher maps with --synth (refused by the config)
            x, t, v = mixed_batch([aug, saug], [1 - cfg.synth_frac, cfg.synth_frac], cfg.batch, rng)
            k = []
        outs = net(x)
        losses = edge_loss(outs, t, v, cfg, teacher=k[0] if k else None)
        opt.zero_grad(set_to_none=True)
        losses["loss"].backward()
        opt.step()
        step += 1
        seen += 1
        for k, val in losses.items():
            acc[k] = acc.get(k, 0.0) + float(val.detach())
        if step % cfg.save_every == 0 or step == cfg.steps:
            dt = (time.perf_counter() - t0) / max(1, seen)
            rec = {"step": step, "lr": _lr_at(cfg, step - 1), "s_per_step": round(dt, 4),
                   **{k: round(v / seen, 5) for k, v in acc.items()}, "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
            if step % cfg.eval_every == 0 or step == cfg.steps:
                rec.update(validate(net, cfg, out, step))
                if rec.get("val_ODS", -1) > best:
                    best = rec["val_ODS"]
                    checkpoint(out / "best.pt")
            checkpoint(last)
            log.write(json.dumps(rec) + "\n")
            log.flush()
            if progress:
                print(json.dumps(rec), flush=True)
            t0, seen, acc = time.perf_counter(), 0, {}
    log.close()
    return rec


def dataclass_from_args(cls, argv, *, prog: str, description: str, required=()):
    """Parse ``--field-name VALUE`` for every field of the dataclass ``cls`` (int, float, str,
    ``int | None``) and build it; the fields in ``required`` must be given."""
    ap = argparse.ArgumentParser(prog=prog, description=description)
    for f in dataclasses.fields(cls):
        typ = {"int": int, "float": float, "str": str}.get(str(f.type).split(" ")[0], str)
        if "None" in str(f.type):
            typ = int
        ap.add_argument("--" + f.name.replace("_", "-"), type=typ, default=f.default,
                        required=f.name in required, help=f"(default {f.default!r})")
    return cls(**vars(ap.parse_args(argv)))


def config_from_args(argv=None) -> EdgeTrainConfig:
    return dataclass_from_args(EdgeTrainConfig, argv, prog="python -m gan.train_edges",
                               description="Train the Stage B v2 outline network on BSDS500 (resumable).",
                               required=("bsds",))


def main(argv=None) -> int:
    cfg = config_from_args(argv)
    train_edges(cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
