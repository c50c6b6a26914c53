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

* **Target** (:func:`line_target`): the sketch's dark strokes against the local paper tone,
  ``clip((blur_sigma(g) - g) / contrast, 0, 1)`` on the sketch's grey ``g`` (paper = 1), with
  ``sigma`` = 6 px at the pairs' own size, scaled with the face.
* **Faces at every size, in context**: each crop is a BSDS500 train photo (its human boundaries
  as the target, pixels drawn by fewer than ``eta`` of the annotators but more than none
  ignored); with probability ``face_frac`` a CUFS pair is pasted onto it at a random scale
  (faces about ``face_min``..``face_max`` px wide), position, small rotation and flip, the
  artist's lines as the target inside and a 3 px band around the pasted edge ignored;
  brightness, contrast, gamma, saturation and colour-balance jitter on the whole crop.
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
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

__all__ = ["LineTrainConfig", "train_lines", "line_target", "LineAugmenter", "export_lines",
           "held_apart_scores", "score_held_apart"]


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

    def __post_init__(self):
        for k in ("steps", "batch", "crop", "width", "threads", "save_every", "eval_every"):
            if int(getattr(self, k)) < 1:
                raise ValueError(f"{k} must be >= 1, got {getattr(self, k)!r}")
        if self.crop < 32:
            raise ValueError(f"crop must be >= 32, got {self.crop!r}")
        for k in ("lr", "sigma", "contrast", "face_min", "face_max"):
            v = float(getattr(self, k))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{k} must be > 0, got {v!r}")
        for k in ("face_frac", "holdout_frac", "eta"):
            v = float(getattr(self, k))
            if not (0 <= v <= 1):
                raise ValueError(f"{k} must be in [0, 1], got {v!r}")
        if int(self.line_stages) not in (0, 1, 2):
            raise ValueError(f"line_stages must be 0, 1 or 2, got {self.line_stages!r}")
        if self.init not in ("new", "edges"):
            raise ValueError(f"init must be 'new' or 'edges', got {self.init!r}")
        if not (math.isfinite(float(self.stage_lr)) and float(self.stage_lr) > 0):
            raise ValueError(f"stage_lr must be > 0, got {self.stage_lr!r}")
        if self.face_min > self.face_max:
            raise ValueError(f"face_min must be <= face_max, got {self.face_min} > {self.face_max}")

    def roots(self) -> list[str]:
        return [r for r in (t.strip() for t in str(self.cufs).split(",")) if r]


def line_target(sketch: np.ndarray, *, sigma: float = 6.0, contrast: float = 0.12) -> np.ndarray:
    """Artist-line ink (H, W) float32 in [0, 1] of a sketch's grey (H, W) in [0, 1] (paper = 1):
    how much darker each pixel is than the paper around it, ``clip((blur_sigma(g) - g) /
    contrast, 0, 1)``. Outlines, features and hair strands come out near 1; shading, which is
    as dark as its surroundings, near 0.

    Example:
        >>> g = np.ones((40, 40), np.float32); g[20, 5:35] = 0.3
        >>> t = line_target(g)
        >>> bool(t[20, 20] > 0.9), bool(t[5, 5] == 0)
        (True, True)
    """
    import cv2

    g = np.asarray(sketch, np.float32)
    if g.ndim != 2:
        raise ValueError(f"sketch must be (H, W) grey, got shape {g.shape}")
    if not (sigma > 0 and contrast > 0):
        raise ValueError(f"sigma and contrast must be > 0, got {sigma!r}, {contrast!r}")
    bg = cv2.GaussianBlur(g, (0, 0), float(sigma), borderType=cv2.BORDER_REFLECT)
    return np.clip((bg - g) / float(contrast), 0, 1).astype(np.float32)


def _cufs_sets(cfg: LineTrainConfig):
    """{subset name: (train pairs, held-apart pairs)}; each pair (name, photo uint8 RGB, sketch
    uint8 grey), the held-apart ones a seeded fifth of the subset."""
    from ._data import cufs_holdout, cufs_pairs

    out = {}
    for root in cfg.roots():
        hold = cufs_holdout(root, cfg.holdout_frac, cfg.seed)
        parts = {}
        for part in ("train", "val"):
            ps = cufs_pairs(root, part, hold, cfg.seed) if (part == "train" or hold) else []
            parts[part] = [(p.name, np.round(p.photo * 255).astype(np.uint8),
                            np.round((1 - p.tone) * 255).astype(np.uint8)) for p in ps]
        out[Path(root).name] = (parts["train"], parts["val"])
    return out


class LineAugmenter:
    """Crops of BSDS500 photos with CUFS faces pasted in at every size: (photo, target, valid)."""

    def __init__(self, faces, bsds, cfg: LineTrainConfig):
        self.faces, self.cfg = faces, cfg
        self.bsds = []  # (photo uint8, consensus float32)
        for img, anns in bsds:
            self.bsds.append((img, np.mean([a > 0 for a in anns], 0).astype(np.float32)))

    def _background(self, rng):
        import cv2

        c, cfg = self.cfg.crop, self.cfg
        img, cons = self.bsds[int(rng.integers(len(self.bsds)))]
        s = float(rng.uniform(0.6, 1.2))
        h, w = cons.shape
        size = (max(c, round(w * s)), max(c, round(h * s)))
        im = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
        cs = cv2.resize(cons, size, interpolation=cv2.INTER_LINEAR)
        y0, x0 = int(rng.integers(size[1] - c + 1)), int(rng.integers(size[0] - c + 1))
        im, cs = im[y0:y0 + c, x0:x0 + c].astype(np.float32) / 255, cs[y0:y0 + c, x0:x0 + c]
        target = (cs >= cfg.eta).astype(np.float32)
        valid = ((cs >= cfg.eta) | (cs <= 0.01)).astype(np.float32)
        return im, target, valid

    def _face(self, photo, target, valid, rng):
        import cv2

        c, cfg = self.cfg.crop, self.cfg
        _, ph, sk = self.faces[int(rng.integers(len(self.faces)))]
        h, w = sk.shape
        face_w = 0.6 * w  # the CUFS faces fill about 60% of the width
        lo, hi = math.log(cfg.face_min / face_w), math.log(cfg.face_max / face_w)
        s = math.exp(rng.uniform(lo, hi))
        ang = float(rng.uniform(-cfg.rotate, cfg.rotate))
        nw, nh = max(8, round(w * s)), max(8, round(h * s))
        interp = cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR
        p = cv2.resize(ph, (nw, nh), interpolation=interp).astype(np.float32) / 255
        g = cv2.resize(sk, (nw, nh), interpolation=interp).astype(np.float32) / 255
        t = line_target(g, sigma=max(2.0, cfg.sigma * s), contrast=cfg.contrast)
        m = np.ones((nh, nw), np.float32)
        if ang:
            rot = cv2.getRotationMatrix2D((nw / 2, nh / 2), ang, 1.0)
            p = cv2.warpAffine(p, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            t = cv2.warpAffine(t, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            m = cv2.warpAffine(m, rot, (nw, nh), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT)
        if rng.random() < 0.5:
            p, t, m = p[:, ::-1], t[:, ::-1], m[:, ::-1]
        # where the pasted image lands in the crop: a random offset that keeps them overlapping
        oy = int(rng.integers(-(nh - min(nh, c) // 2), c - min(nh, c) // 2 + 1))
        ox = int(rng.integers(-(nw - min(nw, c) // 2), c - min(nw, c) // 2 + 1))
        ys, xs = slice(max(0, oy), min(c, oy + nh)), slice(max(0, ox), min(c, ox + nw))
        sy, sx = slice(ys.start - oy, ys.stop - oy), slice(xs.start - ox, xs.stop - ox)
        mm = m[sy, sx] > 0.5
        region = np.zeros((c, c), bool)
        region[ys, xs] = mm
        photo[ys, xs][mm] = p[sy, sx][mm]
        target[ys, xs][mm] = t[sy, sx][mm]
        valid[ys, xs][mm] = 1.0
        # the pasted edge is a photo edge nobody drew: ignore a 3 px band around it (inside the crop)
        band = cv2.morphologyEx(region.astype(np.uint8), cv2.MORPH_GRADIENT, np.ones((7, 7), np.uint8)) > 0
        edge = np.zeros((c, c), bool)
        edge[1:-1, 1:-1] = True  # the crop's own border is not a seam
        valid[band & edge] = 0.0
        return photo, target, valid

    def _jitter(self, x, rng):
        x = x * float(rng.uniform(0.7, 1.3)) + float(rng.uniform(-0.15, 0.15))  # contrast, brightness
        x = x * rng.uniform(0.92, 1.08, size=3).astype(np.float32)                  # colour balance
        gray = x.mean(-1, keepdims=True)
        sat = 0.0 if rng.random() < 0.15 else float(rng.uniform(0.5, 1.3))
        x = gray + sat * (x - gray)
        x = np.clip(x, 0, 1) ** float(math.exp(rng.uniform(-0.35, 0.35)))         # gamma
        return np.clip(x, 0, 1).astype(np.float32)

    def sample(self, rng: np.random.Generator):
        photo, target, valid = self._background(rng)
        photo, target, valid = photo.copy(), target.copy(), valid.copy()
        if self.faces and rng.random() < self.cfg.face_frac:
            photo, target, valid = self._face(photo, target, valid, rng)
        if rng.random() < 0.5:
            photo, target, valid = photo[:, ::-1], target[:, ::-1], valid[:, ::-1]
        return self._jitter(photo, rng), np.ascontiguousarray(target), np.ascontiguousarray(valid)

    def batch(self, n: int, rng: np.random.Generator):
        cols = list(zip(*(self.sample(rng) for _ in range(n))))
        x = torch.from_numpy(np.stack(cols[0])).permute(0, 3, 1, 2).contiguous()
        t = torch.from_numpy(np.stack(cols[1]))[:, None]
        v = torch.from_numpy(np.stack(cols[2]))[:, None]
        return x, t, v


def soft_dice(logit: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
    """1 - 2 sum(pq) / (sum p^2 + sum q^2) per image over valid pixels, mean over the batch."""
    p = torch.sigmoid(logit) * valid
    q = target * valid
    num = 2 * (p * q).sum(dim=(1, 2, 3))
    den = (p * p).sum(dim=(1, 2, 3)) + (q * q).sum(dim=(1, 2, 3))
    return (1 - num / den.clamp(min=1e-6)).mean()


def line_loss(logit, target, valid, cfg: LineTrainConfig) -> dict:
    from ._edgetrain import soft_bce

    bce = soft_bce(logit, target, valid)
    dice = soft_dice(logit, target, valid)
    return {"loss": bce + cfg.w_dice * dice, "bce": bce.detach(), "dice": dice.detach()}


def _lr_at(cfg: LineTrainConfig, step: int) -> float:
    if step < cfg.warmup:
        return cfg.lr * (step + 1) / cfg.warmup
    t = min(1.0, (step - cfg.warmup) / max(1, cfg.steps - cfg.warmup))
    return cfg.lr_min + 0.5 * (cfg.lr - cfg.lr_min) * (1 + math.cos(math.pi * t))


def held_apart_scores(held: dict, drawing, *, scales=(1.0, 0.5)) -> dict:
    """Mean edge F (:func:`sketchcore.metrics.edge_f`, ``evaluation.cufs``'s measure) of
    ``drawing(photo, scale) -> grey (H, W)`` (paper = 1) against the artist on the held-apart
    pairs, per ``"subset@scale"`` (photo and sketch resized by the scale first) and their mean."""
    import cv2

    from sketchcore.metrics import edge_f

    out = {}
    for name, pairs in held.items():
        for s in scales:
            fs = []
            for _, ph, sk in pairs:
                photo, sketch = ph.astype(np.float32) / 255, sk.astype(np.float32) / 255
                if s != 1:
                    size = (round(photo.shape[1] * s), round(photo.shape[0] * s))
                    photo = cv2.resize(photo, size, interpolation=cv2.INTER_AREA)
                    sketch = cv2.resize(sketch, size, interpolation=cv2.INTER_AREA)
                fs.append(edge_f(drawing(photo, s), sketch))
            out[f"{name}@{s:g}"] = round(float(np.mean(fs)), 4) if fs else None
    vals = [v for v in out.values() if v is not None]
    out["mean"] = round(float(np.mean(vals)), 4) if vals else None
    return out


def score_held_apart(net, held: dict, *, low: float = 0.2, high: float = 0.5, scales=(1.0, 0.5)) -> dict:
    """:func:`held_apart_scores` of the line map drawn by :func:`filters.draw_lines`."""
    from filters import draw_lines

    from ._edgenet import predict_heads

    def drawing(photo, s):
        prob = predict_heads(net, photo, want=("lines",))["lines"]
        return 1.0 - draw_lines(prob, low=low, high=high, gap=6.0, min_length=10.0 * s, width=1.0)

    return held_apart_scores(held, drawing, scales=scales)
def train_lines(cfg: LineTrainConfig, *, progress: bool = True, faces=None, bsds=None) -> dict:
    """Train (or resume) the line head on the frozen encoder of ``cfg.edges``; returns the last
    log record. ``faces`` ([(name, photo uint8, sketch uint8)]) and ``bsds`` ([(photo uint8,
    [annotator maps])]) replace the data on disk (the tests use tiny synthetic ones)."""
    from sketchcore import atomic_write

    from ._edgenet import count_parameters, load_edges, save_edges
    from ._edgetrain import load_bsds_train

    torch.set_num_threads(max(1, cfg.threads))
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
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
    # the frozen encoder runs folded (every PDC a plain convolution: the same function, about 2x
    # faster); the unfolded one is what is saved, so that training can go on from the file
    enc = copy.deepcopy(net)
    enc.line_head, enc.line_stages = None, None
    enc.fold()
    enc.line_head, enc.line_stages = head, stages
    groups = [{"params": list(head.parameters()), "scale": 1.0}]
    if stages is not None:
        groups.append({"params": list(stages.parameters()), "scale": float(cfg.stage_lr)})
    opt = torch.optim.AdamW(groups, lr=cfg.lr, weight_decay=cfg.weight_decay)
    step, best = 0, -1.0
    last = out / "last.pt"
    if last.exists():
        blob = torch.load(last, map_location="cpu", weights_only=False)
        head.load_state_dict(blob["head"])
        if stages is not None:
            stages.load_state_dict(blob["stages"])
        opt.load_state_dict(blob["opt"])
        step, best = int(blob["step"]), float(blob.get("best", -1.0))
        rng.bit_generator.state = blob["rng"]
        print(f"resumed from {last} at step {step} (best held-apart edge F {best:.4f})", flush=True)
    atomic_write(out / "config.json", lambda fh: fh.write(json.dumps(dataclasses.asdict(cfg), indent=2).encode()))
    held = {}
    if faces is None:
        sets = _cufs_sets(cfg)
        faces = [p for tr, _ in sets.values() for p in tr]
        held = {k: va for k, (_, va) in sets.items() if va}
    if bsds is None:
        bsds = load_bsds_train(cfg.bsds, "train")
    aug = LineAugmenter(faces, bsds, cfg)
    if progress:
        print(f"{len(faces)} training face pairs, {sum(map(len, held.values()))} held apart, "
              f"{len(bsds)} BSDS photos; line head {count_parameters(head)} parameters", flush=True)
    net.eval()
    enc.eval()
    head.train()
    if stages is not None:
        stages.train()
    log = open(out / "log.jsonl", "a")
    t0, seen, acc, rec = time.perf_counter(), 0, {}, {}

    def checkpoint(path):
        blob = {"format": "sketchify-lines-train", "head": head.state_dict(), "opt": opt.state_dict(),
                "stages": stages.state_dict() if stages is not None else None,
                "step": step, "best": best, "rng": rng.bit_generator.state, "config": dataclasses.asdict(cfg)}
        atomic_write(path, lambda fh: torch.save(blob, fh))

    while step < cfg.steps:
        for g in opt.param_groups:
            g["lr"] = _lr_at(cfg, step) * g.get("scale", 1.0)
        x, t, v = aug.batch(cfg.batch, rng)
        with torch.no_grad():
            feats = enc.stage_features(x, 4 - cfg.line_stages)
        logit = head(x.mean(1, keepdim=True), enc.line_features(feats))
        losses = line_loss(logit, t, v, cfg)
        opt.zero_grad(set_to_none=True)
        losses["loss"].backward()
        opt.step()
        step += 1
        seen += 1
        for k, val in losses.items():
            acc[k] = acc.get(k, 0.0) + float(val.detach())
        if step % cfg.save_every == 0 or step == cfg.steps:
            rec = {"step": step, "lr": round(_lr_at(cfg, step - 1), 7),
                   "s_per_step": round((time.perf_counter() - t0) / max(1, seen), 4),
                   **{k: round(v / seen, 5) for k, v in acc.items()}, "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
            if held and (step % cfg.eval_every == 0 or step == cfg.steps):
                head.eval()
                rec["held_apart_edge_f"] = score_held_apart(enc, held, low=cfg.eval_low, high=cfg.eval_high)
                head.train()  # (the blocks have no dropout or norm: train/eval only matters to the head)
                if rec["held_apart_edge_f"]["mean"] > best:
                    best = rec["held_apart_edge_f"]["mean"]
                    checkpoint(out / "best.pt")
            checkpoint(last)
            log.write(json.dumps(rec) + "\n")
            log.flush()
            if progress:
                print(json.dumps(rec), flush=True)
            t0, seen, acc = time.perf_counter(), 0, {}
    log.close()
    head.eval()
    if cfg.ship:
        extra = {k: v for k, v in meta.items() if k not in ("arch",)}
        extra["lines"] = {"config": dataclasses.asdict(cfg), "step": step, **({"held_apart_edge_f": rec.get(
            "held_apart_edge_f")} if rec.get("held_apart_edge_f") else {})}
        save_edges(cfg.ship, net, extra=extra)
    return rec


def export_lines(train_ckpt, out, *, edges: str | None = None) -> Path:
    """Write the outline network of ``edges`` (default: the one the run named) with the line
    head of a ``python -m gan.train_lines`` checkpoint (``last.pt`` / ``best.pt``) to ``out``:
    a finished or running run's head shipped without touching the run."""
    from ._edgenet import load_edges, save_edges
    from ._model import read_checkpoint

    blob = read_checkpoint(Path(train_ckpt), ("sketchify-lines-train",), "line-head training")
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
    from ._edgetrain import dataclass_from_args
    from ._model import CheckpointError

    cfg = dataclass_from_args(LineTrainConfig, argv, prog="python -m gan.train_lines",
                              description=__doc__.split("\n\n")[0], required=("cufs", "bsds", "edges", "out"))
    try:
        train_lines(cfg)
    except (CheckpointError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
