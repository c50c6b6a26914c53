"""Stage B v1 losses: GAN (LSGAN / vanilla), total variation, balanced BCE, perceptual.

The perceptual loss has two honest backends:

* ``"vgg16"``: VGG16 features (Simonyan & Zisserman 2015; perceptual loss of Johnson et al.
  2016, https://doi.org/10.1007/978-3-319-46475-6_43). The architecture is defined here; the
  weights come from a torchvision-format state dict that the user gives
  (``vgg16-397923af.pth``); nothing is downloaded.
* ``"disc-features"``: discriminator feature matching (pix2pixHD, Wang et al. 2018): L1
  between the PatchGAN's intermediate activations on the real and the generated drawing.
  It needs no pretrained weights. It is *not* a VGG perceptual loss and is named for what it is.
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn

__all__ = ["GANLoss", "tv_loss", "balanced_bce", "VGG16Features", "load_vgg16",
           "PerceptualLoss", "feature_matching_loss"]


class GANLoss(nn.Module):
    """``mode="lsgan"``: least squares (Mao et al. 2017, https://doi.org/10.1109/ICCV.2017.304);
    ``mode="vanilla"``: the original cross-entropy GAN loss (on logits)."""

    def __init__(self, mode: str = "lsgan", real_label: float = 1.0, fake_label: float = 0.0):
        super().__init__()
        if mode not in ("lsgan", "vanilla"):
            raise ValueError(f"mode must be 'lsgan' or 'vanilla', got {mode!r}")
        self.mode = mode
        self.real_label, self.fake_label = float(real_label), float(fake_label)

    def forward(self, pred: torch.Tensor, target_is_real: bool) -> torch.Tensor:
        target = torch.full_like(pred, self.real_label if target_is_real else self.fake_label)
        if self.mode == "lsgan":
            return nn.functional.mse_loss(pred, target)
        return nn.functional.binary_cross_entropy_with_logits(pred, target)


def tv_loss(x: torch.Tensor) -> torch.Tensor:
    """Anisotropic total variation: mean |dx| + mean |dy| over (B, C, H, W)."""
    return (x[..., 1:, :] - x[..., :-1, :]).abs().mean() + (x[..., :, 1:] - x[..., :, :-1]).abs().mean()


def balanced_bce(logit: torch.Tensor, target: torch.Tensor, mask: torch.Tensor | None = None,
                 threshold: float = 0.3) -> torch.Tensor:
    """Class-balanced BCE of HED (Xie & Tu 2015, https://doi.org/10.1109/ICCV.2015.164) for
    soft boundary targets (the fraction of annotators who drew a boundary): pixels above
    ``threshold`` count as edge, below as non-edge, each class weighted by the other's share;
    pixels in between weigh nothing; ``mask`` (B, 1, H, W) selects the samples that have an
    outline target. Returns the weighted mean, ~0.69 for an uninformed prediction."""
    pos = (target >= threshold).float()
    neg = (target <= 0).float()
    if mask is not None:
        pos, neg = pos * mask, neg * mask
    n_pos, n_neg = pos.sum(), neg.sum()
    total = n_pos + n_neg
    if total <= 0:
        return logit.sum() * 0.0
    w = pos * (n_neg / total) + neg * (1.1 * n_pos / total)
    loss = nn.functional.binary_cross_entropy_with_logits(logit, pos, weight=w, reduction="sum")
    # a weighted *mean* (HED sums; a mean keeps the scale independent of the crop size and
    # comparable with the other loss terms, which a plain mean over all pixels is not)
    return loss / w.sum().clamp(min=1e-6)


_VGG16_CFG = [64, 64, "M", 128, 128, "M", 256, 256, 256, "M", 512, 512, 512, "M", 512, 512, 512, "M"]


class VGG16Features(nn.Module):
    """The convolutional part of torchvision's VGG16 (same layer indices, so a torchvision
    state dict loads as is). ``forward`` returns the activations after relu1_2, relu2_2,
    relu3_3 and relu4_3 of an ImageNet-normalised (B, 3, H, W) input in [0, 1]."""

    taps = (3, 8, 15, 22)

    def __init__(self):
        super().__init__()
        layers, c = [], 3
        for v in _VGG16_CFG:
            if v == "M":
                layers.append(nn.MaxPool2d(2, 2))
            else:
                layers += [nn.Conv2d(c, v, 3, padding=1), nn.ReLU(inplace=False)]
                c = v
        self.features = nn.Sequential(*layers)
        self.register_buffer("mean", torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1))

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        if x.shape[1] == 1:
            x = x.expand(-1, 3, -1, -1)
        x = (x - self.mean) / self.std
        out = []
        for i, layer in enumerate(self.features):
            x = layer(x)
            if i in self.taps:
                out.append(x)
            if i >= self.taps[-1]:
                break
        return out


def load_vgg16(path) -> VGG16Features:
    """VGG16 features with weights from a torchvision-format file (``features.N.weight`` keys,
    e.g. ``vgg16-397923af.pth``). Raises FileNotFoundError / ValueError saying what to pass."""
    if path is None:
        raise FileNotFoundError(
            "the vgg16 perceptual loss needs torchvision VGG16 weights: pass --vgg-weights PATH "
            "(a torchvision state dict such as vgg16-397923af.pth; nothing is downloaded), or use "
            "--perceptual disc-features, which needs no weights")
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"VGG16 weights not found: {p} (pass a torchvision vgg16 state dict, "
                                "e.g. vgg16-397923af.pth, or use --perceptual disc-features)")
    try:
        sd = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - any unpickling failure means a bad file
        raise ValueError(f"{p}: not a readable torch state dict ({e})") from e
    if isinstance(sd, dict) and "state_dict" in sd:
        sd = sd["state_dict"]
    net = VGG16Features()
    want = {k for k in net.state_dict() if k.startswith("features.")}
    feats = {k: v for k, v in sd.items() if k in want} if isinstance(sd, dict) else {}
    missing = sorted(want - set(feats))
    if missing:
        raise ValueError(f"{p}: not a torchvision VGG16 state dict (missing {missing[:3]}...)")
    try:
        net.load_state_dict(feats, strict=False)
    except RuntimeError as e:
        raise ValueError(f"{p}: VGG16 weights of the wrong shape ({e})") from e
    net.eval().requires_grad_(False)
    return net


def feature_matching_loss(real_feats: list[torch.Tensor], fake_feats: list[torch.Tensor]) -> torch.Tensor:
    """Mean L1 between discriminator activations (the last, logit, layer excluded)."""
    terms = [nn.functional.l1_loss(f, r.detach()) for r, f in zip(real_feats[:-1], fake_feats[:-1])]
    return torch.stack(terms).mean()


class PerceptualLoss(nn.Module):
    """``backend="vgg16"``: mean L1 between VGG16 features (needs ``vgg_weights``);
    ``backend="disc-features"``: use :func:`feature_matching_loss` with the discriminator
    (``forward(pred, target, disc=..., cond=...)``)."""

    def __init__(self, backend: str = "disc-features", vgg_weights=None):
        super().__init__()
        if backend not in ("vgg16", "disc-features"):
            raise ValueError(f"perceptual backend must be 'vgg16' or 'disc-features', got {backend!r}")
        self.backend = backend
        self.vgg = load_vgg16(vgg_weights) if backend == "vgg16" else None

    def forward(self, pred, target, *, disc=None, cond=None):
        if self.backend == "vgg16":
            fp, ft = self.vgg(pred), self.vgg(target)
            return torch.stack([nn.functional.l1_loss(a, b.detach()) for a, b in zip(fp, ft)]).mean()
        if disc is None or cond is None:
            raise ValueError("the disc-features perceptual loss needs disc= and cond=")
        return feature_matching_loss(disc.features(cond, target), disc.features(cond, pred))
