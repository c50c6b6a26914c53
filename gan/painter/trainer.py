"""Training the painter network without stroke supervision (``sketchify train-painter``):
:class:`PainterConfig`, random photo crops, the loss (the brush's guidance L1 of the rendered
strokes) and the resumable loop :func:`train_painter`."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from .._training import (JsonlLog, load_training_state, require_at_least, require_choice, require_in_range,
                         require_positive, save_checkpoint, write_config)
from .checkpoint import load_painter, save_painter
from .network import DECODERS, PainterNet, grow_painter

__all__ = ["PainterConfig", "train_painter", "default_loss", "with_solved_colours"]


@dataclass
class PainterConfig:
    """Training settings of ``sketchify train-painter`` (saved as ``config.json``)."""

    FIELD_HELP = {
        "photos": "folder of training photos (several joined by the path separator, ':' on Linux)", "out": "run folder (checkpoints, config.json, log)",
        "strokes": "strokes the network predicts per photo (>= 1)",
        "decoder": "'fc' or 'lstm' (the paper's decoders) or 'grid' (per-cell strokes; trains fastest on a CPU)",
        "width": "encoder width (>= 1)", "per_cell": "strokes per grid cell (the grid decoder)", "size": "the network's input side, px",
        "loss_size": "side of the canvas the loss renders on, px (0: size); smaller is faster (strokes are resolution-free)", "style": "abstraction style",
        "batch": "photos per step (>= 1)", "steps": "optimiser steps (>= 1)", "lr": "Adam learning rate (> 0)",
        "beta1": "Adam beta1", "beta2": "Adam beta2", "seed": "random seed", "device": "'cpu' or 'cuda'",
        "threads": "torch CPU threads (0: torch's default)", "save_every": "checkpoint every N steps",
        "resume": "resume from the run folder's last checkpoint",
        "crop_min": "training crops cover a random fraction in [crop_min, 1] of each side of a photo (drawn "
                    "per side, so the aspect varies; 1: the whole photo), resized to size x size as the "
                    "network sees a photo when it paints; 0: the old square crops of the photo at 1.25x "
                    "size on its short side",
        "init": "start a new run from this painter checkpoint, widened to --width (gan.grow_painter: the same "
                "strokes, more encoder capacity; grid decoder only)",
        "colours": "'network': the loss paints with the colours the network predicts; 'solve': with the "
                   "least-squares colours of its stroke shapes (painting.solve_colours, held fixed in the "
                   "backward pass), which is how sketchify.paint uses a painter by default",
        "init_noise": "--init: Gaussian noise, as a fraction of each widened weight's std, that lets the copied "
                      "channels learn apart (0: exact copies, which get equal gradients and stay copies)",
    }

    photos: str = ""
    out: str = "runs/painter"
    strokes: int = 300
    decoder: str = "fc"
    width: int = 64
    per_cell: int = 3
    size: int = 128
    loss_size: int = 0
    style: str = "medium"
    batch: int = 8
    steps: int = 2000
    lr: float = 2e-4
    beta1: float = 0.5
    beta2: float = 0.99
    seed: int = 0
    device: str = "cpu"
    threads: int = 0
    save_every: int = 250
    resume: bool = True
    crop_min: float = 0.0
    init: str = ""
    init_noise: float = 0.01
    colours: str = "network"

    def __post_init__(self):
        if not self.photos:
            raise ValueError("give a folder of training photos (photos=...)")
        require_at_least(self, ("strokes", "width", "per_cell", "batch", "steps", "save_every"))
        if self.loss_size != 0 and not 16 <= int(self.loss_size) <= 4096:
            raise ValueError(f"loss_size must be 0 (the network's size) or 16-4096 px, got {self.loss_size!r}")
        require_choice(self, "decoder", DECODERS)
        require_in_range(self, ("init_noise", "crop_min"))
        require_positive(self, ("lr",))
        require_choice(self, "colours", ("network", "solve"))
        from painting import BRUSHES

        require_choice(self, "style", tuple(BRUSHES))


def _photo_batches(folder, size, batch, seed, crop_min: float = 0.0):
    """Endless random batches of ``size`` x ``size`` photos of the photos in ``folder``
    (several folders joined by ``os.pathsep``, e.g. ``bsds/images/train:cufs/train/photos``),
    with horizontal flips.

    ``crop_min`` > 0: each crop covers a fraction in [crop_min, 1] of the photo's height and,
    drawn apart, of its width, and is resized (area) to ``size`` x ``size``, as
    :meth:`PainterNet.forward` resizes a whole photo; 1 gives the whole photo. ``crop_min`` = 0:
    square ``size`` crops of the photo resized to 1.25 ``size`` on its short side (the first runs'
    data: zoomed in, so less detailed than a whole photo)."""
    import os

    import cv2

    from sketchcore import load_image

    from ..datasets import image_files

    files = [f for d in str(folder).split(os.pathsep) if d for f in image_files(d)]
    if not files:
        raise FileNotFoundError(f"no photos in {folder}")
    # crop_min > 0 keeps twice the network's side, so a crop is downsampled, never blown up
    short = size * (1.25 if crop_min <= 0 else 2.0)
    imgs = []
    for f in files:
        im = load_image(f)
        s = short / min(im.shape[:2])
        imgs.append(cv2.resize(im, (max(size, round(im.shape[1] * s)), max(size, round(im.shape[0] * s))),
                               interpolation=cv2.INTER_AREA))
    rng = np.random.default_rng(seed)
    while True:
        out = []
        for i in rng.integers(0, len(imgs), batch):
            im = imgs[i]
            if crop_min <= 0:
                r, c = rng.integers(0, im.shape[0] - size + 1), rng.integers(0, im.shape[1] - size + 1)
                crop = im[r : r + size, c : c + size]
            else:
                h, w = (max(1, round(n * rng.uniform(crop_min, 1.0))) for n in im.shape[:2])
                r, c = rng.integers(0, im.shape[0] - h + 1), rng.integers(0, im.shape[1] - w + 1)
                crop = cv2.resize(im[r : r + h, c : c + w], (size, size), interpolation=cv2.INTER_AREA)
            if rng.random() < 0.5:
                crop = crop[:, ::-1]
            out.append(np.ascontiguousarray(crop.transpose(2, 0, 1)))
        yield torch.from_numpy(np.stack(out))


def with_solved_colours(params: torch.Tensor, photos: torch.Tensor) -> torch.Tensor:
    """(B, T, 13) ``params`` with each photo's stroke colours replaced by the least-squares
    colours of its stroke shapes on that photo's canvas (:func:`painting.solve_colours`),
    held fixed: the gradient reaches the shapes only (at the squared-error optimum the
    colours' own gradient is zero, the envelope theorem)."""
    from painting import solve_colours

    rgb = torch.stack([solve_colours(p.detach(), x)[:, 10:13] for p, x in zip(params, photos)])
    return torch.cat([params[..., :10], rgb.to(params)], -1)


def default_loss(cfg: PainterConfig):
    """The training loss of ``cfg``: :func:`painting.painter_loss` with the guidance schedule
    of its brush (``cfg.style``) for ``cfg.strokes`` strokes; with ``cfg.colours == "solve"``
    on the strokes of :func:`with_solved_colours`."""
    from painting import guidance_every, painter_loss

    every = guidance_every(cfg.style, cfg.strokes)
    if cfg.colours == "solve":
        return lambda params, photos: painter_loss(with_solved_colours(params, photos), photos, every=every)
    return lambda params, photos: painter_loss(params, photos, every=every)


def train_painter(cfg: PainterConfig, loss_fn=None, progress: bool = True) -> dict:
    """Train the painter without stroke supervision. The loss is the guidance L1 of the
    brush ``cfg.style`` (:func:`default_loss`); ``loss_fn(params (B, T, 13), photos (B, 3,
    S, S)) -> scalar`` replaces it. Adam (lr 2e-4, betas 0.5/0.99 as the paper). Writes
    ``config.json``, ``last.pt`` (resume), ``painter.pt`` and ``log.jsonl`` into ``cfg.out``;
    returns the last logged step, loss and time."""
    from tqdm import tqdm

    loss_fn = default_loss(cfg) if loss_fn is None else loss_fn
    if cfg.threads > 0:
        torch.set_num_threads(cfg.threads)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    write_config(out / "config.json", cfg)
    torch.manual_seed(cfg.seed)
    net, opt, step = _start(cfg, out)
    batches = _photo_batches(cfg.photos, cfg.size, cfg.batch, cfg.seed + step, cfg.crop_min)
    t0 = time.time()
    last, acc = {}, []
    with JsonlLog(out / "log.jsonl") as log, tqdm(total=cfg.steps, initial=step, desc="painter",
                                                    disable=not progress) as bar:
        while step < cfg.steps:
            loss = _train_step(net, opt, loss_fn, next(batches).to(cfg.device), cfg.loss_size)
            step += 1
            acc.append(loss)
            bar.update(1)
            bar.set_postfix(loss=f"{loss:.4f}")
            if step % cfg.save_every == 0 or step == cfg.steps:
                # "loss": the mean since the last record (one batch's loss is noisy)
                last = {"step": step, "loss": float(np.mean(acc)), "loss_last": loss,
                        "time_s": round(time.time() - t0, 1)}
                acc = []
                log.write(last)
                save_checkpoint(out / "last.pt", {"step": step, "model": net.state_dict(), "opt": opt.state_dict()})
                save_painter(out / "painter.pt", net, {"config": dataclasses.asdict(cfg), **last})
    return last


def _start(cfg: PainterConfig, out: Path):
    """The network and its Adam optimiser, resumed from ``out/last.pt`` (or, without it, from
    ``out/painter.pt`` with fresh moments) when asked; and the step."""
    net = PainterNet(cfg.strokes, cfg.decoder, cfg.width, cfg.size, per_cell=cfg.per_cell).to(cfg.device)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr, betas=(cfg.beta1, cfg.beta2))
    step = 0
    if cfg.resume and (out / "last.pt").exists():
        blob = load_training_state(out / "last.pt", map_location=cfg.device)
        net.load_state_dict(blob["model"])
        opt.load_state_dict(blob["opt"])
        for g in opt.param_groups:  # the resumed run's settings, not the saved ones (a run may lower lr)
            g["lr"], g["betas"] = cfg.lr, (cfg.beta1, cfg.beta2)
        step = int(blob["step"])
    elif cfg.init and not (cfg.resume and (out / "painter.pt").exists()):
        old, _ = load_painter(cfg.init)
        if old.strokes != cfg.strokes or old.decoder != cfg.decoder or old.size != cfg.size:
            raise ValueError(f"--init {cfg.init} is a {old.strokes}-stroke {old.decoder} network at {old.size} px; "
                             f"this run asks for {cfg.strokes} / {cfg.decoder} / {cfg.size}")
        net.load_state_dict(grow_painter(old, cfg.width, noise=cfg.init_noise, seed=cfg.seed).state_dict())
        print(f"started from {cfg.init} (width {old.width}) widened to width {cfg.width}", flush=True)
    elif cfg.resume and (out / "painter.pt").exists():
        # a run folder committed without last.pt (Adam's moments triple its size): go on from the
        # weights and step of painter.pt, with fresh moments
        old, meta = load_painter(out / "painter.pt")
        if old.strokes != cfg.strokes or old.decoder != cfg.decoder or old.width != cfg.width:
            raise ValueError(f"{out / 'painter.pt'} is a {old.strokes}-stroke {old.decoder} network of width "
                             f"{old.width}; this run asks for {cfg.strokes} / {cfg.decoder} / {cfg.width}")
        net.load_state_dict(old.state_dict())
        step = int(meta.get("step", 0))
        print(f"resumed from {out / 'painter.pt'} at step {step} (fresh Adam moments: no last.pt)", flush=True)
    return net, opt, step


def _train_step(net, opt, loss_fn, x, loss_size: int = 0) -> float:
    """One Adam step; the loss renders on a ``loss_size`` canvas (the photo area-resized) when
    it is set and differs from the photo's."""
    net.train()
    target = x
    if loss_size and loss_size != x.shape[-1]:
        target = nn.functional.interpolate(x, size=(loss_size, loss_size), mode="area")
    loss = loss_fn(net(x), target)
    opt.zero_grad(set_to_none=True)
    loss.backward()
    opt.step()
    return float(loss.detach())
