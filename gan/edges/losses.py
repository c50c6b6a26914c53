"""The losses of the outline network's heads: RCF's annotator-consensus BCE and the Dice loss
on the boundary maps (:func:`edge_loss`, deep supervision of every side output), a
class-balanced soft BCE against soft targets (a teacher's map, the artists' line target) and
the line head's loss (:func:`line_loss`)."""

from __future__ import annotations

import torch
from torch.nn import functional as F

__all__ = ["consensus_bce", "dice_loss", "soft_bce", "soft_dice", "edge_loss", "line_loss"]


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


def soft_dice(logit: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
    """1 - 2 sum(pq) / (sum p^2 + sum q^2) per image over valid pixels, mean over the batch."""
    p = torch.sigmoid(logit) * valid
    q = target * valid
    num = 2 * (p * q).sum(dim=(1, 2, 3))
    den = (p * p).sum(dim=(1, 2, 3)) + (q * q).sum(dim=(1, 2, 3))
    return (1 - num / den.clamp(min=1e-6)).mean()


def line_loss(logit, target, valid, cfg) -> dict:
    """The line head's loss: :func:`soft_bce` plus ``cfg.w_dice`` x :func:`soft_dice`."""
    bce = soft_bce(logit, target, valid)
    dice = soft_dice(logit, target, valid)
    return {"loss": bce + cfg.w_dice * dice, "bce": bce.detach(), "dice": dice.detach()}
