"""Training the tone head of the Stage B v2 network: a :class:`gan.ToneDecoder` on the *frozen*
encoder of an outline checkpoint, fitted to artist sketches (CUFS pairs), seeded.

Usage (the run behind the tone of ``gan/weights/edges.pt``; see its model card)::

    python -m gan.train_tone --cufs ../shared/data/cufs_student --edges gan/weights/edges.pt \\
        --out gan/weights/edges.pt --steps 1500 --threads 1

The encoder and the outline layers are not touched (the outline map stays bit for bit the
same); the checkpoint written to ``--out`` holds both. Loss: L1 between the tone (paper = 1)
and the artist's sketch on random ``--crop`` px crops with horizontal flips; AdamW with a
cosine schedule. ``--synth DIR`` adds the first ``--synth-n`` renders of ``python -m gan.synth``
(the shading of white objects as the tone target) to the training pairs. The CUFS pairs held
apart (:func:`gan.cufs_split`, 18 of 88, seed 0) are never trained on; the run ends by scoring
them (SSIM, as ``python -m evaluation.cufs`` does).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass

import numpy as np
import torch
from torch.nn import functional as F

from .._training import require_at_least, require_positive, run_main
from ..datasets import cufs_pairs, synthetic_pairs
from .checkpoint import load_edges, save_edges
from .predict import predict_sketch

__all__ = ["ToneTrainConfig", "train_tone", "main"]


@dataclass
class ToneTrainConfig:
    """Everything the tone run depends on (saved in the checkpoint's ``extra``)."""

    cufs: str = ""
    edges: str = ""
    out: str = ""
    steps: int = 1500
    batch: int = 4
    crop: int = 128
    lr: float = 2e-3
    weight_decay: float = 1e-4
    width: int = 24
    holdout: int = 18
    seed: int = 0
    threads: int = 1
    synth: str = ""
    synth_n: int = 70

    def __post_init__(self):
        require_at_least(self, ("steps", "batch", "crop", "width", "threads", "synth_n"))
        require_positive(self, ("lr",))


def _crops(photos, tones, batch, crop, rng):
    xs, ys = [], []
    for _ in range(batch):
        i = int(rng.integers(len(photos)))
        _, h, w = photos[i].shape
        c = min(crop, h, w)
        y0, x0 = int(rng.integers(h - c + 1)), int(rng.integers(w - c + 1))
        x, y = photos[i][:, y0:y0 + c, x0:x0 + c], tones[i][:, y0:y0 + c, x0:x0 + c]
        if rng.random() < 0.5:
            x, y = x.flip(-1), y.flip(-1)
        xs.append(x)
        ys.append(y)
    return torch.stack(xs), torch.stack(ys)


def train_tone(cfg: ToneTrainConfig, *, progress: bool = True, pairs=None) -> dict:
    """Fit a tone head on the frozen encoder of ``cfg.edges`` and write both to ``cfg.out``.

    ``pairs`` (a list of :class:`gan.Pair` with ``tone``) replaces the CUFS training pairs (the
    tests use tiny synthetic ones). Returns the log: loss every 100 steps, time, and (when
    reading CUFS) the held-apart SSIM."""
    torch.set_num_threads(max(1, cfg.threads))
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    net, meta = load_edges(cfg.edges, fold=False)
    for p in net.parameters():
        p.requires_grad_(False)
    head = net.add_tone_head(cfg.width)
    train = pairs if pairs is not None else cufs_pairs(cfg.cufs, "train", cfg.holdout, cfg.seed)
    if cfg.synth:  # the synthetic-data ablation: shaded renders beside the artists' sketches
        train = list(train) + synthetic_pairs(cfg.synth)[:cfg.synth_n]
    photos = [torch.from_numpy(np.ascontiguousarray(p.photo.transpose(2, 0, 1))).float() for p in train]
    tones = [torch.from_numpy(np.ascontiguousarray(1.0 - p.tone)).float()[None] for p in train]  # paper = 1
    opt = torch.optim.AdamW(head.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    net.eval()  # the encoder runs unfolded, as it is saved
    head.train()
    log, hist, t0 = [], [], time.perf_counter()
    for step in range(cfg.steps):
        for g in opt.param_groups:  # cosine to 0, no warm-up (its own formula: the shipped run's rounding)
            g["lr"] = cfg.lr * 0.5 * (1 + math.cos(math.pi * step / cfg.steps))
        x, y = _crops(photos, tones, cfg.batch, cfg.crop, rng)
        with torch.no_grad():
            feats = net.stage_features(x)
        loss = F.l1_loss(torch.sigmoid(head(x.mean(1, keepdim=True), feats)), 1.0 - y)  # tone = ink
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        hist.append(float(loss.detach()))
        if (step + 1) % 100 == 0 or step + 1 == cfg.steps:
            rec = {"step": step + 1, "l1": round(float(np.mean(hist[-100:])), 5),
                   "s": round(time.perf_counter() - t0, 1)}
            log.append(rec)
            if progress:
                print(json.dumps(rec), flush=True)
    head.eval()
    result = {"log": log, "n_pairs": len(train), "train_seconds": round(time.perf_counter() - t0, 1),
              "first_l1": hist[0], "last_l1": float(np.mean(hist[-min(100, len(hist)):]))}
    if pairs is None:
        result["held_apart"] = _score_held_apart(net, cfg)
        if progress:
            print(json.dumps({"held_apart": result["held_apart"]}), flush=True)
    extra = {k: v for k, v in meta.items() if k not in ("arch",)}
    extra["tone"] = {"config": dataclasses.asdict(cfg), "train_seconds": result["train_seconds"],
                     "last_l1": round(result["last_l1"], 5), **({"held_apart": result["held_apart"]}
                                                                 if "held_apart" in result else {})}
    save_edges(cfg.out, net, extra=extra)
    return result


def _score_held_apart(net, cfg: ToneTrainConfig) -> dict:
    """SSIM (scikit-image, data range 1, as ``evaluation.cufs``) of the tone as a drawing
    against the artist's sketch on the CUFS pairs held apart."""
    from skimage.metrics import structural_similarity

    s = []
    for p in cufs_pairs(cfg.cufs, "val", cfg.holdout, cfg.seed):
        tone = predict_sketch(net, p.photo)[1]
        s.append(structural_similarity(1.0 - tone.astype(np.float64), 1.0 - p.tone.astype(np.float64),
                                       data_range=1.0))
    return {"ssim": round(float(np.mean(s)), 4), "n": len(s)}


def main(argv=None) -> int:
    return run_main(ToneTrainConfig, train_tone, argv, prog="python -m gan.train_tone", description=__doc__.split("\n\n")[0],
                    required=("cufs", "edges", "out"))


if __name__ == "__main__":
    sys.exit(main())
