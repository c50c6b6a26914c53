"""Net2Net widening helpers shared by :func:`gan.grow_pidinet` and :func:`gan.grow_painter`
(Chen et al. 2016, https://arxiv.org/abs/1511.05641)."""

from __future__ import annotations

import torch


def channel_maps(old_width: int, new_width: int, mults, gen: torch.Generator):
    """For each stage of ``m * width`` channels (``m`` in ``mults``): the old channel each new
    channel copies (the old ones first, then seeded random picks) and each old channel's number
    of copies (the layers reading a copied channel divide its weights by it)."""
    maps, counts = [], []
    for m in mults:
        c_old, c_new = m * old_width, m * new_width
        g = torch.cat([torch.arange(c_old), torch.randint(0, c_old, (c_new - c_old,), generator=gen)])
        maps.append(g)
        counts.append(torch.bincount(g, minlength=c_old).float())
    return maps, counts


def add_noise(w: torch.Tensor, noise: float, gen: torch.Generator) -> torch.Tensor:
    """``w`` plus Gaussian noise of ``noise`` x its std (breaks the symmetry of copied channels)."""
    if noise > 0 and w.numel() > 1:
        w = w + noise * float(w.std()) * torch.randn(w.shape, generator=gen)
    return w
