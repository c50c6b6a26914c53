"""The feed-forward painter of Im2Painting: photo -> T strokes x 13 parameters in one pass.

Encoder: ResNet-18-style (BasicBlocks 2-2-2-2, 64-128-256-512 channels) on a 128x128 photo,
ending in 512 x 4 x 4 features. Decoders: ``fc`` (D_FC, two fully connected layers; for
abstraction) or ``lstm`` (D_LSTM: FC -> bidirectional LSTM over the T strokes -> FC; for precise
paintings and styles), the paper's two; and ``grid`` (ours, sized for CPU training): a fully
convolutional head on the stride-8/16/32 features pooled to a g x g grid, ``per_cell`` strokes
per cell, each stroke's points as offsets from its cell's centre and its colour as a correction
of the cell's mean colour (see :class:`PainterNet`). Outputs: (B, T, 13) stroke parameters in
[0, 1], in the layout of :func:`painting.params_to_strokes`. Trained without stroke supervision: the loss
(:func:`painting.painter_loss`, the guidance L1 of the configured brush) renders the strokes
and compares them with the photo. ``gan`` imports ``painting`` (which sits below it) for that
loss only.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

#: the painter network shipped with the package (see gan/weights/MODEL_CARD_painter.md)
DEFAULT_PAINTER = Path(__file__).resolve().parent / "weights" / "painter.pt"

__all__ = ["PainterNet", "PainterConfig", "train_painter", "default_loss", "save_painter", "load_painter", "DEFAULT_PAINTER",
           "grow_painter"]


class _Basic(nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.c1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.b1 = nn.BatchNorm2d(cout)
        self.c2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.b2 = nn.BatchNorm2d(cout)
        self.skip = (nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))
                     if stride != 1 or cin != cout else nn.Identity())

    def forward(self, x):
        y = torch.relu(self.b1(self.c1(x)))
        return torch.relu(self.b2(self.c2(y)) + self.skip(x))


def _grid_logits(strokes: int) -> torch.Tensor:
    """(T, 13) logits of small horizontal strokes on a ceil(sqrt T)^2 grid (radius half a cell,
    opacity 0.8, mid-gray): the untrained network's strokes. Left at sigmoid(0) = 0.5, every
    stroke would be as wide as the canvas, and each training step would composite every stroke
    at every pixel (16 s a step at batch 8 on one CPU thread, measured)."""
    g = int(np.ceil(np.sqrt(strokes)))
    cy, cx = torch.meshgrid((torch.arange(g) + 0.5) / g, (torch.arange(g) + 0.5) / g, indexing="ij")
    c = torch.stack([cx.reshape(-1), cy.reshape(-1)], 1)[:strokes]
    d = torch.tensor([0.5 / g, 0.0])
    p = torch.cat([c - d, c, c + d, torch.full((strokes, 2), 0.5 / g), torch.full((strokes, 2), 0.8),
                   torch.full((strokes, 3), 0.5)], 1).clamp(1e-3, 1 - 1e-3)
    return torch.log(p) - torch.log1p(-p)


DECODERS = ("fc", "lstm", "grid")


class PainterNet(nn.Module):
    """ResNet-18-style encoder + ``fc``, ``lstm`` or ``grid`` decoder -> (B, strokes, 13) in [0, 1].

    ``width`` scales the channels (64 in ResNet-18); inputs are resized to ``size`` (128).

    The ``grid`` decoder is a spatial prior the paper's decoders must learn: the photo is cut
    into g x g cells (g = ceil(sqrt(strokes / per_cell))); a 3x3 convolution head on the
    stride-8, stride-16 and stride-32 features, each adaptively pooled to g x g, gives
    ``per_cell`` strokes per cell. A stroke's three points lie within ``reach`` cells of its
    cell's centre (tanh), its radii within one cell, its colour is the cell's mean colour
    corrected in logit space. Strokes are drawn layer by layer (every cell's first stroke, then
    every cell's second, ...; the first ``strokes`` of per_cell * g^2). Untrained, it draws the
    direct optimisation's grid initialisation with the cells' colours, so training starts from a
    mosaic rather than from noise."""

    def __init__(self, strokes: int = 300, decoder: str = "fc", width: int = 64, size: int = 128,
                 hidden: int = 512, per_cell: int = 3, reach: float = 1.5):
        super().__init__()
        if decoder not in DECODERS:
            raise ValueError(f"decoder must be one of {DECODERS}, got {decoder!r}")
        if strokes < 1 or width < 1 or size < 32 or per_cell < 1 or not reach > 0:
            raise ValueError("strokes, width, per_cell must be >= 1, size >= 32, reach > 0")
        self.strokes, self.decoder, self.width, self.size, self.hidden = strokes, decoder, width, size, hidden
        self.per_cell, self.reach = int(per_cell), float(reach)
        w = width
        self.stem = nn.Sequential(nn.Conv2d(3, w, 7, 2, 3, bias=False), nn.BatchNorm2d(w), nn.ReLU(True),
                                  nn.MaxPool2d(3, 2, 1))
        layers, c = [], w
        for i, cout in enumerate((w, 2 * w, 4 * w, 8 * w)):
            layers += [_Basic(c, cout, 1 if i == 0 else 2), _Basic(cout, cout, 1)]
            c = cout
        self.layers = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(4)  # 512 x 4 x 4 for a 128 x 128 input at width 64
        feat = 8 * w * 16
        if decoder == "fc":
            self.head = nn.Sequential(nn.Linear(feat, hidden), nn.ReLU(True), nn.Linear(hidden, strokes * 13))
            with torch.no_grad():  # start from small strokes on a grid, as the direct optimisation does
                self.head[-1].weight.mul_(0.1)
                self.head[-1].bias.copy_(_grid_logits(strokes).reshape(-1))
        elif decoder == "grid":
            self.grid = int(np.ceil(np.sqrt(strokes / self.per_cell)))
            self.lat = nn.ModuleList([nn.Conv2d(c_, hidden // 4, 1) for c_ in (2 * w, 4 * w, 8 * w)])
            self.mix = nn.Sequential(nn.Conv2d(3 * (hidden // 4), hidden // 2, 3, 1, 1), nn.ReLU(True))
            self.cell = nn.Conv2d(hidden // 2, self.per_cell * 13, 3, 1, 1)
            from painting import logit

            with torch.no_grad():  # untrained: the grid initialisation (small strokes, opacity 0.8)
                self.cell.weight.mul_(0.1)
                b = torch.zeros(self.per_cell, 13)
                b[:, 0], b[:, 4] = math.atanh(-0.5 / self.reach), math.atanh(0.5 / self.reach)  # +-half a cell in x
                b[:, 6:8] = logit(0.5)  # radius half a cell
                b[:, 8:10] = logit(0.8)
                self.cell.bias.copy_(b.reshape(-1))
        else:
            self.fc_in = nn.Linear(feat, hidden)
            self.pos = nn.Parameter(torch.randn(strokes, hidden) * 0.02)
            self.lstm = nn.LSTM(hidden, hidden // 2, batch_first=True, bidirectional=True)
            self.fc_out = nn.Linear(hidden, 13)

    def forward(self, photo: torch.Tensor) -> torch.Tensor:
        x = nn.functional.interpolate(photo, size=(self.size, self.size), mode="bilinear", align_corners=False)
        if self.decoder == "grid":
            return self._grid_forward(x)
        f = self.pool(self.layers(self.stem(x * 2 - 1))).flatten(1)
        if self.decoder == "fc":
            out = self.head(f).view(-1, self.strokes, 13)
        else:
            h = torch.relu(self.fc_in(f))[:, None] + self.pos[None]
            out = self.fc_out(self.lstm(h)[0])
        return torch.sigmoid(out)

    def _grid_forward(self, x: torch.Tensor) -> torch.Tensor:
        from painting import logit

        F = nn.functional
        y, feats = self.stem(x * 2 - 1), []
        for i, layer in enumerate(self.layers):
            y = layer(y)
            if i in (3, 5, 7):  # the end of each strided stage: strides 8, 16, 32
                feats.append(y)
        g, k = self.grid, self.per_cell
        z = torch.cat([F.adaptive_avg_pool2d(lat(f), g) for lat, f in zip(self.lat, feats)], 1)
        raw = self.cell(self.mix(z)).view(-1, k, 13, g, g).permute(0, 1, 3, 4, 2).reshape(-1, k * g * g, 13)
        cy, cx = torch.meshgrid((torch.arange(g, dtype=x.dtype) + 0.5) / g, (torch.arange(g, dtype=x.dtype) + 0.5) / g,
                                indexing="ij")
        centre = torch.stack([cx, cy], -1).reshape(1, 1, g * g, 2).expand(1, k, g * g, 2).reshape(1, k * g * g, 2)
        pts = centre.repeat(1, 1, 3) + torch.tanh(raw[..., :6]) * (self.reach / g)
        rad = torch.sigmoid(raw[..., 6:8]) / g
        mean = F.adaptive_avg_pool2d(x, g).clamp(1e-3, 1 - 1e-3).flatten(2).transpose(1, 2)  # (B, g*g, 3)
        rgb = torch.sigmoid(raw[..., 10:13] + logit(mean).repeat(1, k, 1))
        out = torch.cat([pts.clamp(0, 1), rad, torch.sigmoid(raw[..., 8:10]), rgb], -1)
        return out[:, : self.strokes]

    @torch.no_grad()
    def paint(self, image: np.ndarray) -> torch.Tensor:
        """(T, 13) stroke parameters for one float32 RGB photo (H, W, 3)."""
        self.eval()
        x = torch.from_numpy(np.ascontiguousarray(np.asarray(image, np.float32)[..., :3].transpose(2, 0, 1)))[None]
        return self(x)[0]


@torch.no_grad()
def grow_painter(net: PainterNet, width: int, *, noise: float = 0.0, seed: int = 0) -> PainterNet:
    """A wider ``grid`` painter that paints the same strokes as ``net`` (Net2Net widening, Chen
    et al. 2016, https://arxiv.org/abs/1511.05641), to go on training a converged network with
    more encoder capacity instead of starting again.

    Every encoder stage (``width``, 2, 4, 8 x ``width`` channels) gets its new channels as
    copies of randomly chosen old ones (seeded): convolutions and batch norms copy the chosen
    output channels, and the next layer divides the weights reading a copied channel by its
    number of copies, so sums are unchanged. A stage has one channel map, so the identity
    shortcuts of the residual blocks stay exact. Batch statistics of copied channels are copies,
    so the function is the same in training mode too. ``noise`` > 0 adds Gaussian noise of that
    fraction of each widened weight's std (breaks the copies' symmetry; 0 keeps the function).

    Example:
        >>> small = PainterNet(8, "grid", width=4).eval()
        >>> big = grow_painter(small, 6).eval()
        >>> x = torch.rand(1, 3, 64, 64)
        >>> bool(torch.allclose(small(x), big(x), atol=1e-5))
        True
    """
    from ._grow import add_noise, channel_maps

    if net.decoder != "grid":
        raise ValueError(f"grow_painter widens grid painters, not {net.decoder!r} ones")
    width = int(width)
    if width < net.width:
        raise ValueError(f"width can only grow: {net.width} -> {width}")
    with torch.random.fork_rng(devices=[]):  # every weight is overwritten: leave the global stream alone
        new = PainterNet(net.strokes, "grid", width, net.size, hidden=net.hidden, per_cell=net.per_cell,
                         reach=net.reach)
    gen = torch.Generator().manual_seed(int(seed))
    maps, counts = channel_maps(net.width, width, (1, 2, 4, 8), gen)

    def noisy(w):
        return add_noise(w, noise, gen)

    def conv(dst, src, s_in, s_out):  # weights (out, in, k, k): out channels copied, inputs split
        w = src.weight
        if s_out is not None:
            w = w[maps[s_out]]
        if s_in is not None:
            w = w[:, maps[s_in]] / counts[s_in][maps[s_in]].view(1, -1, 1, 1)
        dst.weight.copy_(noisy(w))
        if src.bias is not None:
            dst.bias.copy_(src.bias if s_out is None else src.bias[maps[s_out]])

    def bn(dst, src, s):
        for k in ("weight", "bias", "running_mean", "running_var"):
            getattr(dst, k).copy_(getattr(src, k)[maps[s]])
        dst.num_batches_tracked.copy_(src.num_batches_tracked)

    conv(new.stem[0], net.stem[0], None, 0)
    bn(new.stem[1], net.stem[1], 0)
    s_in = 0
    for i, (ob, nb) in enumerate(zip(net.layers, new.layers)):
        s_out = i // 2  # two blocks per stage
        conv(nb.c1, ob.c1, s_in, s_out)
        bn(nb.b1, ob.b1, s_out)
        conv(nb.c2, ob.c2, s_out, s_out)
        bn(nb.b2, ob.b2, s_out)
        if isinstance(ob.skip, nn.Sequential):
            conv(nb.skip[0], ob.skip[0], s_in, s_out)
            bn(nb.skip[1], ob.skip[1], s_out)
        s_in = s_out
    for lat_new, lat_old, s in zip(new.lat, net.lat, (1, 2, 3)):
        conv(lat_new, lat_old, s, None)
    new.mix.load_state_dict(net.mix.state_dict())
    new.cell.load_state_dict(net.cell.state_dict())
    return new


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
        for k in ("strokes", "width", "per_cell", "batch", "steps", "save_every"):
            if int(getattr(self, k)) < 1:
                raise ValueError(f"{k} must be >= 1, got {getattr(self, k)!r}")
        if self.loss_size != 0 and not 16 <= int(self.loss_size) <= 4096:
            raise ValueError(f"loss_size must be 0 (the network's size) or 16-4096 px, got {self.loss_size!r}")
        if self.decoder not in DECODERS:
            raise ValueError(f"decoder must be one of {DECODERS}, got {self.decoder!r}")
        if not (math.isfinite(self.init_noise) and 0 <= self.init_noise <= 1):
            raise ValueError(f"init_noise must be in [0, 1], got {self.init_noise!r}")
        if not (math.isfinite(self.crop_min) and 0 <= self.crop_min <= 1):
            raise ValueError(f"crop_min must be in [0, 1], got {self.crop_min!r}")
        if not (math.isfinite(self.lr) and self.lr > 0):
            raise ValueError(f"lr must be > 0, got {self.lr!r}")
        if self.colours not in ("network", "solve"):
            raise ValueError(f"colours must be 'network' or 'solve', got {self.colours!r}")
        from painting import BRUSHES

        if self.style not in BRUSHES:
            raise ValueError(f"style must be one of {list(BRUSHES)}")


def _save_torch(path, obj) -> Path:
    """``torch.save`` atomically (:func:`sketchcore.atomic_write`)."""
    from sketchcore import atomic_write

    return atomic_write(path, lambda f: torch.save(obj, f))


def save_painter(path, net: PainterNet, extra: dict | None = None) -> Path:
    """Write a painter checkpoint (architecture, weights, ``extra`` as JSON) atomically."""
    blob = {"format": "sketchify-painter", "version": 1,
            "arch": {"strokes": net.strokes, "decoder": net.decoder, "width": net.width, "size": net.size,
                     "hidden": net.hidden, "per_cell": net.per_cell, "reach": net.reach},
            "model": net.state_dict(), "extra": json.loads(json.dumps(extra or {}, default=str))}
    return _save_torch(path, blob)


def load_painter(path) -> tuple[PainterNet, dict]:
    """(painter network in eval mode, metadata) of a ``sketchify train-painter`` checkpoint;
    :class:`gan.CheckpointError` names the file and the reason."""
    from ._model import CheckpointError, read_checkpoint

    blob = read_checkpoint(path, ("sketchify-painter",), "painter")
    try:
        net = PainterNet(**blob["arch"])
        net.load_state_dict(blob["model"])
    except (KeyError, RuntimeError, TypeError, ValueError) as e:
        raise CheckpointError(f"{path}: checkpoint does not match the painter network ({e})") from e
    return net.eval(), blob.get("extra", {})


_PAINTER_CACHE: dict = {}


def cached_painter(path) -> tuple[PainterNet, dict]:
    """:func:`load_painter` once per checkpoint path per process (the CLI checks the file
    before any work, then paints every photo with the same network)."""
    key = str(Path(path).resolve())
    if key not in _PAINTER_CACHE:
        _PAINTER_CACHE[key] = load_painter(path)
    return _PAINTER_CACHE[key]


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

    from ._data import _images, _load

    files = [f for d in str(folder).split(os.pathsep) if d for f in _images(d)]
    if not files:
        raise FileNotFoundError(f"no photos in {folder}")
    # crop_min > 0 keeps twice the network's side, so a crop is downsampled, never blown up
    short = size * (1.25 if crop_min <= 0 else 2.0)
    imgs = []
    for f in files:
        im = _load(f)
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

    from sketchcore import atomic_write_text

    loss_fn = default_loss(cfg) if loss_fn is None else loss_fn
    if cfg.threads > 0:
        torch.set_num_threads(cfg.threads)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "config.json", json.dumps(dataclasses.asdict(cfg), indent=2) + "\n")
    torch.manual_seed(cfg.seed)
    net, opt, step = _start(cfg, out)
    batches = _photo_batches(cfg.photos, cfg.size, cfg.batch, cfg.seed + step, cfg.crop_min)
    t0 = time.time()
    last, acc = {}, []
    with open(out / "log.jsonl", "a") as log, tqdm(total=cfg.steps, initial=step, desc="painter",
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
                log.write(json.dumps(last) + "\n")
                log.flush()
                _save_torch(out / "last.pt", {"step": step, "model": net.state_dict(), "opt": opt.state_dict()})
                save_painter(out / "painter.pt", net, {"config": dataclasses.asdict(cfg), **last})
    return last


def _start(cfg: PainterConfig, out: Path):
    """The network and its Adam optimiser, resumed from ``out/last.pt`` (or, without it, from
    ``out/painter.pt`` with fresh moments) when asked; and the step."""
    net = PainterNet(cfg.strokes, cfg.decoder, cfg.width, cfg.size, per_cell=cfg.per_cell).to(cfg.device)
    opt = torch.optim.Adam(net.parameters(), lr=cfg.lr, betas=(cfg.beta1, cfg.beta2))
    step = 0
    if cfg.resume and (out / "last.pt").exists():
        blob = torch.load(out / "last.pt", map_location=cfg.device, weights_only=False)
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
