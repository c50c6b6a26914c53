"""The translator's training crops: :class:`CropDataset` turns :class:`gan.Pair` lists into
random crops (seeded per epoch and index) with flips, and computes the Stage A input maps once
per photo."""

from __future__ import annotations

import numpy as np
import torch

from ..datasets import Pair
from .inputs import make_input

__all__ = ["CropDataset"]


class CropDataset(torch.utils.data.Dataset):
    """Random ``crop`` x ``crop`` windows (with horizontal flips) of a list of pairs.

    Each item is a dict: ``x`` (C, crop, crop) network input, ``outline`` and ``tone``
    (1, crop, crop) targets (zeros when absent) and ``has_outline``/``has_tone`` flags.
    Crops are drawn from ``np.random.default_rng((seed, epoch, index))``, so a run is
    reproducible; call :meth:`set_epoch` every epoch. ``repeat`` lists each pair that many
    times per epoch (to balance sources).
    """

    def __init__(self, pairs: list[Pair], crop: int = 128, *, use_stage_a: bool = True,
                 seed: int = 0, repeat: int = 1, train: bool = True):
        if not pairs:
            raise ValueError("no training pairs")
        self.crop, self.seed, self.repeat, self.train = int(crop), int(seed), int(repeat), train
        self.epoch = 0
        self.items = []
        for p in pairs:
            x = make_input(p.photo, use_stage_a)
            h, w = x.shape[1:]
            if min(h, w) < self.crop:  # upscale small photos so that a crop fits
                import cv2

                s = self.crop / min(h, w)
                size = (int(np.ceil(w * s)), int(np.ceil(h * s)))
                x = np.stack([cv2.resize(c, size, interpolation=cv2.INTER_LINEAR) for c in x])
                p = Pair(p.photo, *(None if a is None else cv2.resize(a, size, interpolation=cv2.INTER_LINEAR)
                                    for a in (p.outline, p.tone)), name=p.name)
            self.items.append((x, p.outline, p.tone, p.name))

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __len__(self) -> int:
        return len(self.items) * self.repeat

    def __getitem__(self, i: int) -> dict:
        x, o, t, _ = self.items[i % len(self.items)]
        h, w = x.shape[1:]
        c = self.crop
        if self.train:
            rng = np.random.default_rng((self.seed, self.epoch, i))
            r0, c0 = int(rng.integers(0, h - c + 1)), int(rng.integers(0, w - c + 1))
            flip = bool(rng.integers(0, 2))
        else:
            r0, c0, flip = (h - c) // 2, (w - c) // 2, False

        def cut(a):
            a = a[..., r0 : r0 + c, c0 : c0 + c]
            return np.ascontiguousarray(a[..., ::-1]) if flip else np.ascontiguousarray(a)

        zero = np.zeros((1, c, c), np.float32)
        return {
            "x": torch.from_numpy(cut(x)),
            "outline": torch.from_numpy(cut(o[None])) if o is not None else torch.from_numpy(zero),
            "tone": torch.from_numpy(cut(t[None])) if t is not None else torch.from_numpy(zero),
            "has_outline": torch.tensor(float(o is not None)),
            "has_tone": torch.tensor(float(t is not None)),
        }
