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

import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from .._training import (JsonlLog, StepMeter, dataclass_from_args, load_training_state, require_at_least,
                         require_choice, require_in_range, require_positive, save_checkpoint, lr_at, write_config)
from .augment import EdgeAugmenter, mixed_batch
from .bsds import load_bsds_train, load_synth_edges, score_maps, val_names, write_val_maps
from .checkpoint import TRAIN_FORMAT, load_edges
from .grow import grow_pidinet
from .losses import edge_loss
from .network import _LAYOUT, PiDiNet, count_parameters
from .predict import predict_edges

__all__ = ["EdgeTrainConfig", "train_edges", "config_from_args", "main"]


@dataclass
class EdgeTrainConfig:
    """Everything the run depends on (saved inside every checkpoint and as config.json)."""

    bsds: str = ""
    out: str = "checkpoints/edges_v2"
    split: str = "train"
    width: int = 20
    dil: int = 8
    context_from: int = 0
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
        require_at_least(self, ("width", "crop", "batch", "save_every", "eval_every", "rotations"))
        require_positive(self, ("lr",))
        require_positive(self, ("lr_min", "weight_decay", "w_dice", "w_side", "w_teacher"), allow_zero=True)
        require_choice(self, "stages", (4, 5))
        require_choice(self, "conv", ("depthwise", "dense"))
        require_in_range(self, ("synth_frac", "eta"))
        if self.synth and self.teacher:
            raise ValueError("--synth and --teacher do not combine: the teacher maps cover BSDS photos only")
        if self.teacher:
            sc = _parse_scales(self.teacher_scales)
            if not sc:
                raise ValueError(f"teacher_scales must list scales such as '0.5,1,1.5', got {self.teacher_scales!r}")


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
    small, _ = load_edges(cfg.init, fold=False)
    if small.dil != cfg.dil or small.layout != _LAYOUT or small.context_from != cfg.context_from:
        raise ValueError(f"--init {cfg.init}: its context modules (dil={small.dil}, context_from="
                         f"{small.context_from}) or layout differ from this run's")
    net = grow_pidinet(small, width=cfg.width, conv=cfg.conv, noise=cfg.init_noise, seed=cfg.seed)
    if cfg.stages > net.stages:
        net = grow_pidinet(net, stages=cfg.stages, seed=cfg.seed)
    print(f"started from {cfg.init} ({count_parameters(small)} parameters, width {small.width}, "
          f"{small.conv}, {small.stages} stages) grown to width {cfg.width}, {cfg.conv}, {net.stages} stages "
          f"({count_parameters(net)} parameters)", flush=True)
    return net.train()


def _edge_data(cfg: EdgeTrainConfig, out: Path):
    """(BSDS augmenter, synthetic-render augmenter or None, number of photos) of the run."""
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
    return aug, saug, len(data)


def _edge_step(net: PiDiNet, opt, cfg: EdgeTrainConfig, aug, saug, rng) -> dict:
    """One optimiser step on a batch of crops (mixed with the synthetic renders if any): the losses."""
    if saug is None:
        x, t, v, *k = aug.batch(cfg.batch, rng)
    else:  # no teacher maps with --synth (refused by the config)
        x, t, v = mixed_batch([aug, saug], [1 - cfg.synth_frac, cfg.synth_frac], cfg.batch, rng)
        k = []
    losses = edge_loss(net(x), t, v, cfg, teacher=k[0] if k else None)
    opt.zero_grad(set_to_none=True)
    losses["loss"].backward()
    opt.step()
    return losses


def train_edges(cfg: EdgeTrainConfig, *, progress: bool = True) -> dict:
    """Train (or resume) and return the last log record."""
    torch.set_num_threads(max(1, cfg.threads))
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    last = out / "last.pt"
    torch.manual_seed(cfg.seed)  # kaiming init of the PDC weights draws from the default generator
    net = _grown_start(cfg) if cfg.init and not last.exists() else PiDiNet(cfg.width, cfg.dil, conv=cfg.conv,
                                                                               stages=cfg.stages,
                                                                               context_from=cfg.context_from)
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    rng = np.random.default_rng(cfg.seed)
    step, best = 0, -1.0
    if last.exists():
        blob = load_training_state(last)
        net.load_state_dict(blob["model"])
        opt.load_state_dict(blob["opt"])
        step, best = blob["step"], blob.get("best", -1.0)
        rng.bit_generator.state = blob["rng"]
        print(f"resumed from {last} at step {step} (best val ODS {best:.4f})", flush=True)
    write_config(out / "config.json", cfg)
    aug, saug, n_photos = _edge_data(cfg, out)
    print(f"{n_photos} photos, {count_parameters(net)} parameters", flush=True)
    net.train()
    meter, rec = StepMeter(), {}

    def checkpoint(path):
        save_checkpoint(path, {"format": TRAIN_FORMAT, "model": net.state_dict(), "opt": opt.state_dict(),
                               "step": step, "best": best, "rng": rng.bit_generator.state,
                               "config": dataclasses.asdict(cfg)})

    with JsonlLog(out / "log.jsonl", echo=progress) as log:
        while step < cfg.steps:
            for g in opt.param_groups:
                g["lr"] = lr_at(cfg, step)
            meter.add(_edge_step(net, opt, cfg, aug, saug, rng))
            step += 1
            if step % cfg.save_every == 0 or step == cfg.steps:
                rec = meter.record(step, lr_at(cfg, step - 1))
                if step % cfg.eval_every == 0 or step == cfg.steps:
                    rec.update(validate(net, cfg, out, step))
                    if rec.get("val_ODS", -1) > best:
                        best = rec["val_ODS"]
                        checkpoint(out / "best.pt")
                checkpoint(last)
                log.write(rec)
                meter.reset()
    return rec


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
