"""Training the v1 translator: typed config, seeds, resume, validation, sample grids, DDP.

Single process::

    sketchify train --bsds ../shared/data/bsds500 --cufs ../shared/data/cufs_student \
        --synth data/synth --steps 3000 --out runs/learned

Several processes (CPU with gloo, or GPUs with NCCL)::

    torchrun --nproc_per_node 2 -m gan.train --bsds ... --out runs/ddp

Every checkpoint has its :class:`TrainConfig` beside it (``config.json``) and inside it.
"""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from sketchcore import save_image

from .._training import (JsonlLog, dataclass_from_args, load_config, load_training_state, require_at_least,
                         require_choice, require_positive, save_checkpoint, write_config)
from ..datasets import bsds_pairs, cufs_pairs, folder_pairs, pencil_pairs, synthetic_pairs
from .data import CropDataset
from .inputs import input_channels
from .losses import GANLoss, PerceptualLoss, balanced_bce, tv_loss
from .model import save_translator
from .nets import PatchDiscriminator, UNetTranslator, init_weights

__all__ = ["TrainConfig", "train", "build_datasets", "evaluate_translator", "config_from_args", "TRAIN_HELP"]


#: one line of help per TrainConfig field (``sketchify train --help``)
TRAIN_HELP = {
    "out": "run folder: checkpoints, config.json, log and sample grids",
    "bsds": "BSDS500 root (train split trains the outline, val validates)",
    "cufs": "CUFS root (photo -> artist sketch pairs train the tone)",
    "synth": "folder written by 'python -m gan.synth' (pyvista renders)",
    "pencil": "photo folder with filters.pencil as a weak tone target",
    "pairs": "folder with photos/ and sketches/ (same stems): your own style",
    "pairs_target": "what the --pairs sketches train: 'tone' or 'outline'",
    "bsds_repeat": "BSDS photos per epoch, as a multiple", "cufs_repeat": "CUFS pairs per epoch, as a multiple",
    "synth_repeat": "synthetic renders per epoch, as a multiple",
    "pencil_repeat": "pencil photos per epoch, as a multiple", "pairs_repeat": "--pairs per epoch, as a multiple",
    "cufs_holdout": "CUFS pairs held out for validation (seeded)",
    "bsds_limit": "use only the first N BSDS photos", "use_stage_a": "feed the Stage A maps with the photo",
    "base": "U-Net channels at full resolution (>= 1)", "depth": "U-Net down-samplings (>= 1)",
    "crop": "training crop side, px (a multiple of 2**depth)", "batch": "crops per step (>= 1)",
    "steps": "optimiser steps (>= 1)", "lr": "Adam learning rate (> 0)", "beta1": "Adam beta1",
    "beta2": "Adam beta2", "w_bce": "weight of the balanced BCE on the outline (>= 0)",
    "w_l1": "weight of the L1 on the tone (>= 0)", "w_tv": "weight of total variation on the tone (>= 0)",
    "w_gan": "weight of the PatchGAN loss (0 turns the discriminators off)",
    "gan_mode": "'lsgan' or 'vanilla'", "w_perc": "weight of the perceptual loss (>= 0)",
    "perceptual": "'disc-features' (no weights needed), 'vgg16' (needs --vgg-weights) or 'none'",
    "vgg_weights": "torchvision VGG16 state dict for --perceptual vgg16 (never downloaded)",
    "disc_width": "PatchGAN channels of the first layer", "seed": "random seed",
    "device": "'cpu' or 'cuda'", "threads": "torch CPU threads (0: torch's default)",
    "val_every": "validate every N steps", "save_every": "checkpoint every N steps",
    "val_images": "validation photos per source", "resume": "resume from the run folder's last checkpoint",
}


@dataclass
class TrainConfig:
    """Everything a training run depends on (saved as ``config.json`` beside checkpoints).

    Data (any subset; at least one): ``bsds`` root (train split for training, val for
    validation), ``cufs`` root (seeded hold-out of ``cufs_holdout`` pairs), ``synth`` folder of
    ``python -m gan.synth``, ``pencil`` photo folder (procedural pencil tone), ``pairs`` folder
    (``photos/`` + ``sketches/``, the sketch trains ``pairs_target``). ``*_repeat`` balance the
    sources per epoch.

    Model: ``base``/``depth`` of the U-Net, ``use_stage_a`` (photo + Stage A maps, or photo
    only). Losses: ``w_bce`` (balanced BCE on the outline), ``w_l1`` (tone), ``w_tv``, ``w_gan``
    (0 disables the discriminators), ``gan_mode`` (``lsgan``/``vanilla``), ``w_perc`` with
    ``perceptual`` = ``disc-features`` (no weights needed), ``vgg16`` (needs ``vgg_weights``)
    or ``none``.
    """

    out: str = "runs/learned"
    bsds: str | None = None
    cufs: str | None = None
    synth: str | None = None
    pencil: str | None = None
    pairs: str | None = None
    pairs_target: str = "tone"
    bsds_repeat: int = 4
    cufs_repeat: int = 4
    synth_repeat: int = 1
    pencil_repeat: int = 1
    pairs_repeat: int = 1
    cufs_holdout: int = 18
    bsds_limit: int | None = None
    use_stage_a: bool = True
    base: int = 16
    depth: int = 4
    crop: int = 128
    batch: int = 8
    steps: int = 3000
    lr: float = 2e-4
    beta1: float = 0.5
    beta2: float = 0.999
    w_bce: float = 2.0
    w_l1: float = 10.0
    w_tv: float = 0.02
    w_gan: float = 0.05
    gan_mode: str = "lsgan"
    w_perc: float = 1.0
    perceptual: str = "disc-features"
    vgg_weights: str | None = None
    disc_width: int = 32
    seed: int = 0
    device: str = "cpu"
    threads: int = 0
    val_every: int = 250
    save_every: int = 500
    val_images: int = 8
    resume: bool = True

    def __post_init__(self):
        require_at_least(self, ("base", "depth", "crop", "batch", "steps", "val_every", "save_every"))
        if self.crop % (2**self.depth):
            raise ValueError(f"crop ({self.crop}) must be a multiple of 2**depth ({2**self.depth})")
        require_positive(self, ("lr",))
        require_positive(self, ("w_bce", "w_l1", "w_tv", "w_gan", "w_perc"), allow_zero=True)
        require_choice(self, "gan_mode", ("lsgan", "vanilla"))
        require_choice(self, "perceptual", ("disc-features", "vgg16", "none"))
        if self.perceptual == "disc-features" and self.w_gan == 0 and self.w_perc > 0:
            raise ValueError("perceptual 'disc-features' needs the discriminator (w_gan > 0); "
                             "use --perceptual none or vgg16")
        if not any((self.bsds, self.cufs, self.synth, self.pencil, self.pairs)):
            raise ValueError("no training data: give at least one of bsds, cufs, synth, pencil, pairs")

    def save(self, path) -> None:
        write_config(path, self)

    @classmethod
    def load(cls, path) -> "TrainConfig":
        return cls(**load_config(cls, path))


def build_datasets(cfg: TrainConfig):
    """(training CropDataset, validation dict of name -> list of Pair)."""
    pairs, reps = [], []
    val: dict = {}
    if cfg.bsds:
        pairs.append(bsds_pairs(cfg.bsds, "train", limit=cfg.bsds_limit))
        reps.append(cfg.bsds_repeat)
        try:
            val["bsds"] = bsds_pairs(cfg.bsds, "val", limit=cfg.val_images)
        except FileNotFoundError:
            pass
    if cfg.cufs:
        pairs.append(cufs_pairs(cfg.cufs, "train", cfg.cufs_holdout, cfg.seed))
        reps.append(cfg.cufs_repeat)
        if cfg.cufs_holdout > 0:
            val["cufs"] = cufs_pairs(cfg.cufs, "val", cfg.cufs_holdout, cfg.seed)
    if cfg.synth:
        pairs.append(synthetic_pairs(cfg.synth))
        reps.append(cfg.synth_repeat)
    if cfg.pencil:
        pairs.append(pencil_pairs(cfg.pencil, rng=cfg.seed))
        reps.append(cfg.pencil_repeat)
    if cfg.pairs:
        pairs.append(folder_pairs(cfg.pairs, cfg.pairs_target))
        reps.append(cfg.pairs_repeat)
    sets = [CropDataset(p, cfg.crop, use_stage_a=cfg.use_stage_a, seed=cfg.seed + 7919 * i, repeat=r)
            for i, (p, r) in enumerate(zip(pairs, reps))]
    return torch.utils.data.ConcatDataset(sets), val


@torch.no_grad()
def evaluate_translator(net, val: dict, use_stage_a: bool, device="cpu", inputs: dict | None = None) -> dict:
    """Validation numbers: balanced BCE and best-threshold F (1-px tolerance proxy, not the
    BSDS protocol) of the outline on BSDS val images; L1 and SSIM of the tone on held-out CUFS.

    ``inputs`` (a dict kept by the caller) caches the network inputs per pair name, so that
    periodic validation computes the Stage A maps once per run, not once per validation."""
    from scipy import ndimage as ndi
    from skimage.metrics import structural_similarity

    from .inputs import make_input

    was = net.training
    net.eval()
    res = {}
    inputs = {} if inputs is None else inputs

    def x_of(p):
        if p.name not in inputs:
            inputs[p.name] = torch.from_numpy(make_input(p.photo, use_stage_a))[None].to(device)
        return inputs[p.name]

    if val.get("bsds"):
        bces, fs = [], []
        for p in val["bsds"]:
            x = x_of(p)
            out = net(x)
            t = torch.from_numpy(p.outline)[None, None].to(device)
            bces.append(float(balanced_bce(out["outline_logit"], t)))
            o = out["outline"][0, 0].cpu().numpy()
            gt = p.outline > 0
            near_gt = ndi.binary_dilation(gt, iterations=1)
            best = 0.0
            for th in (0.3, 0.5, 0.7, 0.85):
                pr = o >= th
                if not pr.any():
                    continue
                prec = float((pr & near_gt).sum()) / pr.sum()
                rec = float((ndi.binary_dilation(pr, iterations=1) & gt).sum()) / max(gt.sum(), 1)
                best = max(best, 2 * prec * rec / max(prec + rec, 1e-9))
            fs.append(best)
        res["bsds_val_bce"] = float(np.mean(bces))
        res["bsds_val_f_proxy"] = float(np.mean(fs))
    if val.get("cufs"):
        l1s, ss = [], []
        for p in val["cufs"]:
            x = x_of(p)
            tone = net(x)["tone"][0, 0].cpu().numpy()
            l1s.append(float(np.abs(tone - p.tone).mean()))
            ss.append(float(structural_similarity(1 - tone, 1 - p.tone, data_range=1.0)))
        res["cufs_val_l1"] = float(np.mean(l1s))
        res["cufs_val_ssim"] = float(np.mean(ss))
    net.train(was)
    return res


def _grid(batch, out, path):
    """Sample grid: input photo | outline target | outline | tone target | tone (rows = samples)."""
    n = min(4, batch["x"].shape[0])
    rows = []
    for i in range(n):
        ph = batch["x"][i, :3].permute(1, 2, 0).cpu().numpy()
        cols = [ph] + [np.repeat(1 - a[i, 0].detach().cpu().numpy()[..., None], 3, 2)
                       for a in (batch["outline"], out["outline"], batch["tone"], out["tone"])]
        rows.append(np.hstack(cols))
    save_image(path, (np.clip(np.vstack(rows), 0, 1) * 255 + 0.5).astype(np.uint8))


def _dist_info():
    ws = int(os.environ.get("WORLD_SIZE", "1"))
    return ws, int(os.environ.get("RANK", "0")), int(os.environ.get("LOCAL_RANK", "0"))


@dataclass
class _Nets:
    """What one training run optimises: the generator, the discriminators (one per head, or
    None without the GAN loss), their optimisers, the losses; ``Gm``/``Dm`` are the same nets
    wrapped for DDP (or themselves)."""

    G: nn.Module
    Ds: nn.ModuleDict | None
    opt_g: torch.optim.Optimizer
    opt_d: torch.optim.Optimizer | None
    perc: nn.Module | None
    gan_loss: GANLoss
    c_in: int
    Gm: nn.Module = None
    Dm: nn.Module | None = None

    @property
    def use_gan(self) -> bool:
        return self.Ds is not None

    def disc(self, head):
        return self.Dm.module[head] if hasattr(self.Dm, "module") else self.Dm[head]


def _init_device(cfg: TrainConfig, world: int, local_rank: int) -> torch.device:
    """The device of this process; under torchrun, the process group (gloo on CPU, NCCL on CUDA)."""
    import torch.distributed as dist

    device = torch.device(cfg.device)
    if world > 1:
        if not dist.is_initialized():
            dist.init_process_group("nccl" if device.type == "cuda" else "gloo")
        if device.type == "cuda":
            device = torch.device("cuda", local_rank)
            torch.cuda.set_device(device)
    if cfg.threads > 0:
        torch.set_num_threads(cfg.threads)
    return device


def _build_nets(cfg: TrainConfig, device) -> _Nets:
    """Generator and discriminators initialised from ``cfg.seed``, with Adam and the losses."""
    gen = torch.Generator().manual_seed(cfg.seed)
    torch.manual_seed(cfg.seed)  # dropout-free nets; BN and cuDNN only (no global use elsewhere)
    c_in = input_channels(cfg.use_stage_a)
    G = init_weights(UNetTranslator(c_in, cfg.base, cfg.depth), generator=gen).to(device)
    use_gan = cfg.w_gan > 0
    Ds = nn.ModuleDict({h: init_weights(PatchDiscriminator(3 + 1, cfg.disc_width), generator=gen)
                        for h in ("outline", "tone")}).to(device) if use_gan else None
    opt_g = torch.optim.Adam(G.parameters(), lr=cfg.lr, betas=(cfg.beta1, cfg.beta2))
    opt_d = torch.optim.Adam(Ds.parameters(), lr=cfg.lr, betas=(cfg.beta1, cfg.beta2)) if use_gan else None
    perc = PerceptualLoss(cfg.perceptual, cfg.vgg_weights).to(device) if cfg.perceptual != "none" else None
    return _Nets(G, Ds, opt_g, opt_d, perc, GANLoss(cfg.gan_mode), c_in)


def _resume(nets: _Nets, ckpt: Path, device) -> int:
    """Load ``last.pt`` into the nets and optimisers; the step it was saved at."""
    blob = load_training_state(ckpt, map_location=device)
    nets.G.load_state_dict(blob["model"])
    nets.opt_g.load_state_dict(blob["opt_g"])
    if nets.use_gan and blob.get("disc") is not None:
        nets.Ds.load_state_dict(blob["disc"])
        nets.opt_d.load_state_dict(blob["opt_d"])
    return int(blob["step"])


def _wrap_ddp(nets: _Nets, world: int, device) -> None:
    nets.Gm, nets.Dm = nets.G, nets.Ds
    if world > 1:
        from torch.nn.parallel import DistributedDataParallel as DDP

        ids = [device.index] if device.type == "cuda" else None
        nets.Gm = DDP(nets.G, device_ids=ids)
        nets.Dm = DDP(nets.Ds, device_ids=ids) if nets.use_gan else None


def _loader(cfg: TrainConfig, data, world: int, rank: int):
    """(sampler, DataLoader): seeded shuffling, one shard per process under DDP."""
    if world > 1:
        sampler = torch.utils.data.distributed.DistributedSampler(data, world, rank, shuffle=True, seed=cfg.seed)
    else:
        sampler = torch.utils.data.RandomSampler(data, generator=torch.Generator().manual_seed(cfg.seed))
    loader = torch.utils.data.DataLoader(data, batch_size=cfg.batch, sampler=sampler, drop_last=True,
                                         num_workers=0)
    return sampler, loader


def _d_step(nets: _Nets, photo, pred, targets, sel, logs) -> None:
    """One optimiser step of the discriminators (real target vs generated, per head)."""
    nets.opt_d.zero_grad(set_to_none=True)
    ld = 0.0
    for h in ("outline", "tone"):
        if sel[h].any():
            D = nets.disc(h)
            c, r, f = photo[sel[h]], targets[h][sel[h]], pred[h][sel[h]].detach()
            ld = ld + 0.5 * (nets.gan_loss(D(c, r), True) + nets.gan_loss(D(c, f), False))
    if torch.is_tensor(ld):
        ld.backward()
        nets.opt_d.step()
        logs["d"] = float(ld.detach())


def _g_loss(cfg: TrainConfig, nets: _Nets, photo, pred, targets, sel, logs):
    """The generator's loss: balanced BCE (outline), L1 + perceptual (tone), TV, adversarial."""
    lg = pred["outline"].sum() * 0.0
    if sel["outline"].any():
        m = sel["outline"][:, None, None, None].float()
        lb = balanced_bce(pred["outline_logit"], targets["outline"], mask=m.expand_as(targets["outline"]))
        lg = lg + cfg.w_bce * lb
        logs["bce"] = float(lb.detach())
    if sel["tone"].any():
        s = sel["tone"]
        l1 = (pred["tone"][s] - targets["tone"][s]).abs().mean()
        lg = lg + cfg.w_l1 * l1
        logs["l1"] = float(l1.detach())
        if nets.perc is not None and cfg.w_perc > 0:
            lp = nets.perc(pred["tone"][s], targets["tone"][s], disc=nets.disc("tone") if nets.use_gan else None,
                           cond=photo[s])
            lg = lg + cfg.w_perc * lp
            logs["perc"] = float(lp.detach())
    # TV smooths the tone only: on the outline it fights thin lines
    lg = lg + cfg.w_tv * tv_loss(pred["tone"])
    if nets.use_gan:
        la = 0.0
        for h in ("outline", "tone"):
            if sel[h].any():
                la = la + nets.gan_loss(nets.disc(h)(photo[sel[h]], pred[h][sel[h]]), True)
        if torch.is_tensor(la):
            lg = lg + cfg.w_gan * la
            logs["g_adv"] = float(la.detach())
    return lg


def _train_step(cfg: TrainConfig, nets: _Nets, batch, device):
    """Discriminators then generator on one batch: (generator output, loss logs)."""
    x = batch["x"].to(device)
    photo = x[:, :3]
    pred = nets.Gm(x)
    targets = {h: batch[h].to(device) for h in ("outline", "tone")}
    sel = {h: batch[f"has_{h}"].to(device) > 0 for h in ("outline", "tone")}
    logs: dict = {}
    if nets.use_gan:
        _d_step(nets, photo, pred, targets, sel, logs)
    nets.opt_g.zero_grad(set_to_none=True)
    _g_loss(cfg, nets, photo, pred, targets, sel, logs).backward()
    nets.opt_g.step()
    return pred, logs


def _save_checkpoints(cfg: TrainConfig, nets: _Nets, out: Path, step: int, last_val: dict, t0: float) -> None:
    """``last.pt`` (everything needed to resume) and ``model.pt`` (the generator), atomically."""
    cfg_d = dataclasses.asdict(cfg)
    blob = {"format": "sketchify-train", "version": 1, "step": step,
            "config": cfg_d, "model": nets.G.state_dict(),
            "opt_g": nets.opt_g.state_dict(), "disc": nets.Ds.state_dict() if nets.use_gan else None,
            "opt_d": nets.opt_d.state_dict() if nets.use_gan else None,
            "arch": {"in_channels": nets.c_in, "base": cfg.base, "depth": cfg.depth,
                     "use_stage_a": cfg.use_stage_a},
            "extra": {"config": cfg_d, "step": step, "val": last_val}}
    save_checkpoint(out / "last.pt", blob)
    save_translator(out / "model.pt", nets.G, use_stage_a=cfg.use_stage_a,
                    extra={"config": cfg_d, "step": step, "val": last_val,
                           "train_time_s": round(time.time() - t0, 1)})


def train(cfg: TrainConfig, progress: bool = True) -> dict:
    """Train (or resume) the translator. Returns the last validation numbers.

    Writes into ``cfg.out``: ``config.json``, ``last.pt`` (full state for resuming),
    ``model.pt`` (generator only, for inference), ``log.jsonl`` (losses and validation) and
    ``samples_<step>.png``. Under ``torchrun`` (``WORLD_SIZE`` > 1) it runs DDP: gloo on CPU,
    NCCL on CUDA; rank 0 writes the files.
    """
    import torch.distributed as dist
    from tqdm import tqdm

    world, rank, local_rank = _dist_info()
    device = _init_device(cfg, world, local_rank)
    out = Path(cfg.out)
    if rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        cfg.save(out / "config.json")
    nets = _build_nets(cfg, device)
    ckpt = out / "last.pt"
    step = _resume(nets, ckpt, device) if cfg.resume and ckpt.exists() else 0
    _wrap_ddp(nets, world, device)
    data, val = build_datasets(cfg)
    sampler, loader = _loader(cfg, data, world, rank)
    steps_per_epoch = max(1, len(loader))
    last_val: dict = {}
    val_inputs: dict = {}  # network inputs of the validation pairs, computed once
    logf = JsonlLog(out / "log.jsonl") if rank == 0 else None
    bar = tqdm(total=cfg.steps, initial=step, desc="train", disable=not progress or rank != 0)
    t0 = time.time()
    while step < cfg.steps:
        epoch = step // steps_per_epoch
        for ds in data.datasets:
            ds.set_epoch(epoch)
        if hasattr(sampler, "set_epoch"):
            sampler.set_epoch(epoch)
        for batch in loader:
            if step >= cfg.steps:
                break
            pred, logs = _train_step(cfg, nets, batch, device)
            step += 1
            bar.update(1)
            bar.set_postfix({k: f"{v:.3f}" for k, v in logs.items()})
            if rank != 0:
                continue
            if step % cfg.val_every == 0 or step == cfg.steps:
                last_val = evaluate_translator(nets.G, val, cfg.use_stage_a, device, val_inputs)
                logf.write({"step": step, "time_s": round(time.time() - t0, 1), **logs, **last_val})
                _grid({k: batch[k] for k in ("x", "outline", "tone")}, pred, out / f"samples_{step:06d}.png")
            if step % cfg.save_every == 0 or step == cfg.steps:
                _save_checkpoints(cfg, nets, out, step, last_val, t0)
    bar.close()
    if logf:
        logf.close()
    if world > 1:
        dist.barrier()
    return last_val


def config_from_args(argv=None) -> TrainConfig:
    """Build a :class:`TrainConfig` from ``--field value`` flags (every field is a flag; ``--config
    JSON`` starts from a saved config.json, the flags override it)."""
    return dataclass_from_args(TrainConfig, argv, prog="sketchify train", description="Train the Stage B translator.",
                               helps=TRAIN_HELP, config_flag=True)
