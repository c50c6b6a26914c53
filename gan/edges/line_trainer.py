"""Training the line head of the Stage B v2 network on artists' lines: a decoder on the *frozen*
encoder of an outline checkpoint, fitted to the dark strokes of artist sketches (CUFS student,
AR and XM2VTS pairs), faces at every size and in context; resumable, seeded.

Usage (the run behind the line head of ``gan/weights/edges.pt``; see its model card)::

    python -m gan.train_lines --cufs ../shared/data/cufs_student,../shared/data/cufs_more/ar,../shared/data/cufs_more/xm2vts \\
        --bsds ../shared/data/bsds500 --edges gan/weights/edges.pt --out checkpoints/lines_v1 \\
        --steps 3400 --threads 1   # the shipped run: see the model card for its resumes
    python -m gan.train_lines ... --ship gan/weights/edges.pt      # write the finished head into a checkpoint

Run it again with the same ``--out`` to resume from ``last.pt`` (head, optimiser, step, random
state); ``--steps`` may be raised to go on.

Recipe:

* **Target** (:func:`gan.line_target`): the sketch's dark strokes against the local paper tone,
  ``clip((blur_sigma(g) - g) / contrast, 0, 1)`` on the sketch's grey ``g`` (paper = 1), with
  ``sigma`` = 6 px at the pairs' own size, scaled with the face.
* **Faces at every size, in context**: each crop is a BSDS500 train photo (its human boundaries
  as the target, pixels drawn by fewer than ``eta`` of the annotators but more than none
  ignored); with probability ``face_frac`` a CUFS pair is pasted onto it at a random scale
  (faces about ``face_min``..``face_max`` px wide), position, small rotation and flip, the
  artist's lines as the target inside and a 3 px band around the pasted edge ignored;
  brightness, contrast, gamma, saturation and colour-balance jitter on the whole crop.
  ``redraw_frac`` of the pasted faces are first shrunk to a small face (``face_min`` up to
  ``redraw_width`` / 1.25 px), their target taken there, and then both enlarged to about
  ``redraw_width`` px as the styles' face redraw enlarges small faces (bicubic photo, up to 4x):
  the head learns what an artist draws of a small face from the blurred, enlarged face it is
  shown at run time.
* **Loss**: class-balanced soft BCE plus ``w_dice`` x a soft Dice term, on the line head's map.
* **Frozen encoder**: the outline (boundary) head and the tone head stay bit for bit the same,
  so the BSDS500 numbers of the boundary head do not move; one encoder pass gives all heads.
  ``--line-stages 1`` or ``2`` gives the line head its own copy of the encoder's last stage(s)
  (:meth:`PiDiNet.add_line_stages`, about 35k parameters a stage), fine-tuned with it at
  ``stage_lr`` x the learning rate; the shared encoder, and so the other heads, still do not
  move. ``--init edges`` starts from the line head (and stages) of ``--edges``.
* **Held apart**: a seeded fifth of each CUFS subset (:func:`gan.cufs_split`, seed 0; for the
  CUHK student subset the same 18 pairs as the tone head's) is never trained on; every
  ``--eval-every`` steps the line map, drawn by :func:`filters.draw_lines`, is scored by
  :func:`evaluation`'s edge F against the artist on those pairs at full and half size
  (``log.jsonl``; ``best.pt`` keeps the best mean).
"""

from __future__ import annotations

import copy
import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from .._training import (JsonlLog, StepMeter, load_training_state, lr_at, read_checkpoint, require_at_least,
                         require_choice, require_in_range, require_positive, run_main, save_checkpoint, write_config)
from .bsds import load_bsds_train
from .checkpoint import load_edges, save_edges
from .line_data import LineAugmenter, cufs_faces, score_held_apart
from .losses import line_loss
from .network import count_parameters

__all__ = ["LineTrainConfig", "train_lines", "export_lines", "main"]

_FORMAT = "sketchify-lines-train"


@dataclass
class LineTrainConfig:
    """Everything the line run depends on (saved in every checkpoint and as config.json)."""

    cufs: str = ""          # comma-separated CUFS-layout roots (ROOT/train/{photos,sketches})
    bsds: str = ""          # BSDS500 root (train photos as backgrounds and scene targets)
    edges: str = ""         # the outline checkpoint whose encoder is used (frozen)
    out: str = ""
    ship: str = ""          # write the network with its new line head here when the run ends
    steps: int = 7000
    batch: int = 4
    crop: int = 176
    lr: float = 2e-3
    lr_min: float = 2e-5
    warmup: int = 100
    weight_decay: float = 1e-4
    width: int = 16
    holdout_frac: float = 0.2
    seed: int = 0
    threads: int = 1
    face_frac: float = 0.75
    face_min: float = 40.0
    face_max: float = 400.0
    rotate: float = 10.0
    eta: float = 0.3
    sigma: float = 6.0
    contrast: float = 0.12
    w_dice: float = 1.0
    save_every: int = 100
    eval_every: int = 500
    eval_low: float = 0.2
    eval_high: float = 0.5
    line_stages: int = 0    # 1 or 2: fine-tune the line head's own copy of the encoder's last stage(s)
    stage_lr: float = 0.25  # the copied stages' learning rate, a fraction of lr
    init: str = "new"       # "new" head, or "edges": start from the line head (and stages) of --edges
    redraw_frac: float = 0.0    # of the faces pasted: shrunk, then enlarged as the face redraw does
    redraw_width: float = 160.0  # the width the face redraw enlarges small faces to (FACE_WIDTH)

    def __post_init__(self):
        require_at_least(self, ("steps", "batch", "crop", "width", "threads", "save_every", "eval_every"))
        require_at_least(self, ("crop",), 32)
        require_positive(self, ("lr", "sigma", "contrast", "face_min", "face_max", "stage_lr", "redraw_width"))
        require_in_range(self, ("face_frac", "holdout_frac", "eta", "redraw_frac"))
        require_choice(self, "line_stages", (0, 1, 2))
        require_choice(self, "init", ("new", "edges"))
        if self.face_min > self.face_max:
            raise ValueError(f"face_min must be <= face_max, got {self.face_min} > {self.face_max}")

    def roots(self) -> list[str]:
        return [r for r in (t.strip() for t in str(self.cufs).split(",")) if r]


def _line_model(cfg: LineTrainConfig):
    """(network, its metadata, line head, the head's own stages or None, frozen encoder): the
    outline network of ``cfg.edges`` frozen, with a new line head (or, ``init='edges'``, its own)
    and the stages it fine-tunes trainable; the encoder a folded copy (every PDC a plain
    convolution: the same function, about 2x faster) sharing the head and stages, while the
    unfolded network is what is saved, so that training can go on from the file."""
    net, meta = load_edges(cfg.edges, fold=False)
    own = cfg.init == "edges" and net.line_head is not None and net.line_head.width == cfg.width
    if cfg.init == "edges" and not own:
        raise ValueError(f"init='edges' needs a line head of width {cfg.width} in {cfg.edges}")
    kept_stages = net.line_stages if own else None
    net.line_stages = None
    for p in net.parameters():
        p.requires_grad_(False)
    head = net.line_head if own else net.add_line_head(cfg.width)
    stages = None
    if cfg.line_stages:
        if kept_stages is not None and len(kept_stages) == 4 * cfg.line_stages:
            net.line_stages = stages = kept_stages
        else:
            stages = net.add_line_stages(cfg.line_stages)
    trainable = list(head.parameters()) + (list(stages.parameters()) if stages is not None else [])
    for p in trainable:
        p.requires_grad_(True)
    enc = copy.deepcopy(net)
    enc.line_head, enc.line_stages = None, None
    enc.fold()
    enc.line_head, enc.line_stages = head, stages
    return net, meta, head, stages, enc


def _line_optimizer(cfg: LineTrainConfig, head, stages) -> torch.optim.Optimizer:
    """AdamW over the head (and the copied stages at ``stage_lr`` x the rate: each group's ``scale``)."""
    groups = [{"params": list(head.parameters()), "scale": 1.0}]
    if stages is not None:
        groups.append({"params": list(stages.parameters()), "scale": float(cfg.stage_lr)})
    return torch.optim.AdamW(groups, lr=cfg.lr, weight_decay=cfg.weight_decay)


def _resume(last: Path, head, stages, opt, rng) -> tuple[int, float]:
    """Load ``last.pt`` into the head, stages, optimiser and random stream: (step, best)."""
    blob = load_training_state(last)
    head.load_state_dict(blob["head"])
    if stages is not None:
        stages.load_state_dict(blob["stages"])
    opt.load_state_dict(blob["opt"])
    rng.bit_generator.state = blob["rng"]
    step, best = int(blob["step"]), float(blob.get("best", -1.0))
    print(f"resumed from {last} at step {step} (best held-apart edge F {best:.4f})", flush=True)
    return step, best


def _line_data(cfg: LineTrainConfig, faces, bsds):
    """(training faces, held-apart faces per subset, BSDS photos): from disk unless given."""
    held = {}
    if faces is None:
        sets = cufs_faces(cfg)
        faces = [p for tr, _ in sets.values() for p in tr]
        held = {k: va for k, (_, va) in sets.items() if va}
    if bsds is None:
        bsds = load_bsds_train(cfg.bsds, "train")
    return faces, held, bsds


def _line_step(enc, head, opt, aug: LineAugmenter, cfg: LineTrainConfig, rng) -> dict:
    """One optimiser step of the head (and its stages) on a batch of crops: the losses."""
    x, t, v = aug.batch(cfg.batch, rng)
    with torch.no_grad():
        feats = enc.stage_features(x, 4 - cfg.line_stages)
    logit = head(x.mean(1, keepdim=True), enc.line_features(feats))
    losses = line_loss(logit, t, v, cfg)
    opt.zero_grad(set_to_none=True)
    losses["loss"].backward()
    opt.step()
    return losses


def _ship(cfg: LineTrainConfig, net, meta: dict, step: int, rec: dict) -> None:
    """Write the network with its new line head to ``cfg.ship`` (the run's config and scores in ``extra``)."""
    extra = {k: v for k, v in meta.items() if k not in ("arch",)}
    extra["lines"] = {"config": dataclasses.asdict(cfg), "step": step, **({"held_apart_edge_f": rec.get(
        "held_apart_edge_f")} if rec.get("held_apart_edge_f") else {})}
    save_edges(cfg.ship, net, extra=extra)


def train_lines(cfg: LineTrainConfig, *, progress: bool = True, faces=None, bsds=None) -> dict:
    """Train (or resume) the line head on the frozen encoder of ``cfg.edges``; returns the last
    log record. ``faces`` ([(name, photo uint8, sketch uint8)]) and ``bsds`` ([(photo uint8,
    [annotator maps])]) replace the data on disk (the tests use tiny synthetic ones)."""
    torch.set_num_threads(max(1, cfg.threads))
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    net, meta, head, stages, enc = _line_model(cfg)
    opt = _line_optimizer(cfg, head, stages)
    step, best = 0, -1.0
    last = out / "last.pt"
    if last.exists():
        step, best = _resume(last, head, stages, opt, rng)
    write_config(out / "config.json", cfg)
    faces, held, bsds = _line_data(cfg, faces, bsds)
    aug = LineAugmenter(faces, bsds, cfg)
    if progress:
        print(f"{len(faces)} training face pairs, {sum(map(len, held.values()))} held apart, "
              f"{len(bsds)} BSDS photos; line head {count_parameters(head)} parameters", flush=True)
    net.eval()
    enc.eval()
    head.train()
    if stages is not None:
        stages.train()
    meter, rec = StepMeter(), {}

    def checkpoint(path):
        save_checkpoint(path, {"format": _FORMAT, "head": head.state_dict(), "opt": opt.state_dict(),
                               "stages": stages.state_dict() if stages is not None else None,
                               "step": step, "best": best, "rng": rng.bit_generator.state,
                               "config": dataclasses.asdict(cfg)})

    with JsonlLog(out / "log.jsonl", echo=progress) as log:
        while step < cfg.steps:
            for g in opt.param_groups:
                g["lr"] = lr_at(cfg, step) * g.get("scale", 1.0)
            meter.add(_line_step(enc, head, opt, aug, cfg, rng))
            step += 1
            if step % cfg.save_every == 0 or step == cfg.steps:
                rec = meter.record(step, round(lr_at(cfg, step - 1), 7))
                if held and (step % cfg.eval_every == 0 or step == cfg.steps):
                    head.eval()
                    rec["held_apart_edge_f"] = score_held_apart(enc, held, low=cfg.eval_low, high=cfg.eval_high)
                    head.train()  # (the blocks have no dropout or norm: train/eval only matters to the head)
                    if rec["held_apart_edge_f"]["mean"] > best:
                        best = rec["held_apart_edge_f"]["mean"]
                        checkpoint(out / "best.pt")
                checkpoint(last)
                log.write(rec)
                meter.reset()
    head.eval()
    if cfg.ship:
        _ship(cfg, net, meta, step, rec)
    return rec


def export_lines(train_ckpt, out, *, edges: str | None = None) -> Path:
    """Write the outline network of ``edges`` (default: the one the run named) with the line
    head of a ``python -m gan.train_lines`` checkpoint (``last.pt`` / ``best.pt``) to ``out``:
    a finished or running run's head shipped without touching the run."""
    blob = read_checkpoint(Path(train_ckpt), (_FORMAT,), "line-head training")
    cfg = blob["config"]
    net, meta = load_edges(edges or cfg["edges"], fold=False)
    net.line_stages = None
    net.add_line_head(int(cfg["width"])).load_state_dict(blob["head"])
    if blob.get("stages") is not None:
        net.add_line_stages(int(cfg["line_stages"])).load_state_dict(blob["stages"])
    extra = {k: v for k, v in meta.items() if k not in ("arch",)}
    extra["lines"] = {"config": cfg, "step": int(blob["step"]), "from": str(train_ckpt)}
    return save_edges(out, net.eval(), extra=extra)


def main(argv=None) -> int:
    return run_main(LineTrainConfig, train_lines, argv, prog="python -m gan.train_lines", description=__doc__.split("\n\n")[0],
                    required=("cufs", "bsds", "edges", "out"))


if __name__ == "__main__":
    sys.exit(main())
