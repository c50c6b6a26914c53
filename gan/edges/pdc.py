"""Pixel difference convolutions (PDC; Su et al. 2021, "Pixel Difference Networks for
Efficient Edge Detection", https://arxiv.org/abs/2108.07009): classical gradient operators with
learnable weights, the 3x3 depthwise convolutions of :class:`gan.PiDiNet`.

* ``"cv"``: a plain 3x3 convolution;
* ``"cd"`` (central difference): ``y = sum_i w_i (x_i - x_c)``;
* ``"ad"`` (angular difference): ``y = sum_i w_i (x_i - x_{i'})``, i' the clockwise neighbour;
* ``"rd"`` (radial difference): 5x5 support, ``y = sum_i w_i (x_{outer i} - x_{inner i})``.

Each PDC is linear in its weights, so it *folds* into a plain convolution (:func:`pdc_kernel`);
training runs the folded kernel too, and :meth:`PDCConv.folded` gives the ``nn.Conv2d`` that
inference uses (tested equal to the explicit differences, :func:`pdc_explicit`).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

__all__ = ["PDC_TYPES", "pdc_kernel", "pdc_explicit", "PDCConv"]

PDC_TYPES = ("cv", "cd", "ad", "rd")
# clockwise neighbour of each of the 9 positions of a flattened 3x3 window (PiDiNet's "ad")
_AD_PERM = [3, 0, 1, 6, 4, 2, 7, 8, 5]
_AD_INV = [1, 2, 5, 0, 4, 8, 3, 6, 7]  # its inverse: the clockwise neighbour of position i
# PiDiNet's "carv4" layout: per stage (cd, ad, rd, cv)

def pdc_kernel(weight: torch.Tensor, kind: str) -> tuple[torch.Tensor, int]:
    """Fold a PDC's (Cout, Cin/g, 3, 3) weight into a plain kernel; returns (kernel, padding)."""
    if kind == "cv":
        return weight, 1
    if kind == "cd":
        k = weight.clone()
        k[:, :, 1, 1] = k[:, :, 1, 1] - weight.sum(dim=(2, 3))
        return k, 1
    if kind == "ad":
        s = weight.shape
        w = weight.reshape(s[0], s[1], 9)
        return (w - w[:, :, _AD_PERM]).reshape(s), 1
    if kind == "rd":
        s = weight.shape
        w = weight.reshape(s[0], s[1], 9)
        buf = w.new_zeros(s[0], s[1], 25)
        buf[:, :, [0, 2, 4, 10, 14, 20, 22, 24]] = w[:, :, 1:]
        buf[:, :, [6, 7, 8, 11, 13, 16, 17, 18]] = -w[:, :, 1:]
        return buf.reshape(s[0], s[1], 5, 5), 2
    raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")


def pdc_explicit(x: torch.Tensor, weight: torch.Tensor, kind: str, groups: int = 1) -> torch.Tensor:
    """The pixel differences computed literally (unfolded windows), for tests: slow, exact."""
    b, c, h, w = x.shape
    if kind == "rd":
        win = F.unfold(x, 5, padding=2).reshape(b, c, 25, h, w)
        outer = win[:, :, [0, 2, 4, 10, 14, 20, 22, 24]]
        inner = win[:, :, [6, 7, 8, 11, 13, 16, 17, 18]]
        diff = outer - inner  # (B, C, 8, H, W) against weights 1..8
        wts = weight.reshape(weight.shape[0], weight.shape[1], 9)[:, :, 1:]
    else:
        win = F.unfold(x, 3, padding=1).reshape(b, c, 9, h, w)
        if kind == "cv":
            diff = win
        elif kind == "cd":
            diff = win - win[:, :, 4:5]
        elif kind == "ad":
            diff = win - win[:, :, _AD_INV]
        else:
            raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")
        wts = weight.reshape(weight.shape[0], weight.shape[1], 9)
    cout, cin_g = wts.shape[:2]
    out = []
    for g in range(groups):
        d = diff[:, g * cin_g:(g + 1) * cin_g]  # (B, cin_g, K, H, W)
        wg = wts[g * (cout // groups):(g + 1) * (cout // groups)]  # (cout_g, cin_g, K)
        out.append(torch.einsum("bckhw,ock->bohw", d, wg))
    return torch.cat(out, 1)


class PDCConv(nn.Module):
    """A 3x3 pixel difference convolution (``kind`` in :data:`PDC_TYPES`), run folded."""

    def __init__(self, cin: int, cout: int, kind: str, groups: int = 1):
        super().__init__()
        if kind not in PDC_TYPES:
            raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")
        self.kind, self.groups = kind, groups
        self.weight = nn.Parameter(torch.empty(cout, cin // groups, 3, 3))
        nn.init.kaiming_normal_(self.weight, nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        k, pad = pdc_kernel(self.weight, self.kind)
        return F.conv2d(x, k, padding=pad, groups=self.groups)

    def folded(self) -> nn.Conv2d:
        k, pad = pdc_kernel(self.weight.detach(), self.kind)
        conv = nn.Conv2d(self.weight.shape[1] * self.groups, self.weight.shape[0], k.shape[-1],
                         padding=pad, groups=self.groups, bias=False)
        conv.weight.data.copy_(k)
        return conv
