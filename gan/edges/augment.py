"""HED-style augmentation of the outline network's training photos: random scales,
rotations, flips and crops of (photo, annotator maps), and batches mixed from several sources."""

from __future__ import annotations

import numpy as np
import torch

__all__ = ["EdgeAugmenter", "mixed_batch"]


def mixed_batch(augs, fracs, n: int, rng: np.random.Generator):
    """A batch of ``n`` crops drawn from several augmenters: ``fracs[i]`` is the chance that a
    crop comes from ``augs[i]`` (the counts are one multinomial draw); (photos, consensus,
    valid), concatenated in the augmenters' order."""
    counts = rng.multinomial(n, np.asarray(fracs, float) / np.sum(fracs))
    parts = [a.batch(int(m), rng) for a, m in zip(augs, counts) if m]
    return tuple(torch.cat([p[i] for p in parts]) for i in range(3))


class EdgeAugmenter:
    """HED-style augmentation of (photo, annotator maps) into (photo, consensus, valid) crops.

    Scales are drawn from ``n_scales`` fixed levels in [scale_min, scale_max], precomputed
    once: each annotator's map is resized by area and kept where > 0 before averaging, so that
    a boundary survives down-scaling as a line.
    """

    def __init__(self, data, *, crop: int, scale_min: float, scale_max: float, rotations: int,
                 n_scales: int = 5, teachers=None):
        import cv2

        self.crop, self.rotations = crop, rotations
        self.levels = np.linspace(scale_min, scale_max, n_scales)
        if teachers is not None and len(teachers) != len(data):
            raise ValueError(f"{len(teachers)} teacher maps for {len(data)} photos")
        self.teachers = None if teachers is None else []  # per photo, per level: uint8 0..255
        self.items = []  # per photo, per level: (photo uint8, consensus uint8 0..255)
        for i, (img, anns) in enumerate(data):
            if teachers is not None:
                if teachers[i].shape != img.shape[:2]:
                    raise ValueError(f"teacher map {i} is {teachers[i].shape}, its photo {img.shape[:2]}")
                tk = np.asarray(teachers[i], np.float32)
                self.teachers.append([])
            per = []
            for s in self.levels:
                h, w = img.shape[:2]
                size = (max(8, round(w * s)), max(8, round(h * s)))
                interp = cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR
                im = cv2.resize(img, size, interpolation=interp)
                if teachers is not None:  # a soft map: resized like the photo
                    self.teachers[-1].append(np.round(255 * np.clip(cv2.resize(tk, size, interpolation=interp),
                                                                    0, 1)).astype(np.uint8))
                if s < 1:
                    bs = [(cv2.resize(a.astype(np.float32), size, interpolation=cv2.INTER_AREA) > 0)
                          for a in anns]
                else:
                    bs = [cv2.resize(a, size, interpolation=cv2.INTER_NEAREST) > 0 for a in anns]
                cons = np.mean(bs, 0)
                per.append((im, np.round(cons * 255).astype(np.uint8)))
            self.items.append(per)

    def sample(self, rng: np.random.Generator):
        import cv2

        c = self.crop
        i = rng.integers(len(self.items))
        per = self.items[i]
        j = rng.integers(len(per))
        im, lab = per[j]
        h, w = lab.shape
        angle = 360.0 * rng.integers(self.rotations) / self.rotations
        # rotate about a random centre, straight into a crop x crop window
        cx, cy = rng.uniform(0, w), rng.uniform(0, h)
        if angle % 90 == 0:
            cx, cy = rng.uniform(min(c / 2, w / 2), max(w - c / 2, w / 2)), rng.uniform(min(c / 2, h / 2), max(h - c / 2, h / 2))
        m = cv2.getRotationMatrix2D((cx, cy), angle, 1.0)
        m[0, 2] += c / 2 - cx
        m[1, 2] += c / 2 - cy
        photo = cv2.warpAffine(im, m, (c, c), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT_101)
        cons = cv2.warpAffine(lab, m, (c, c), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                              borderValue=0)
        valid = cv2.warpAffine(np.ones_like(lab), m, (c, c), flags=cv2.INTER_NEAREST,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        out = [photo, cons, valid]
        if self.teachers is not None:  # the same warp as the photo (a soft map: bilinear)
            out.append(cv2.warpAffine(self.teachers[i][j], m, (c, c), flags=cv2.INTER_LINEAR,
                                      borderMode=cv2.BORDER_REFLECT_101))
        if rng.random() < 0.5:
            out = [a[:, ::-1] for a in out]
        return tuple(np.ascontiguousarray(a) for a in out)

    def batch(self, n: int, rng: np.random.Generator):
        """(photos (n, 3, c, c), consensus, valid) float tensors, and the teacher maps (n, 1, c,
        c) in [0, 1] when the augmenter has them."""
        cols = list(zip(*(self.sample(rng) for _ in range(n))))
        x = torch.from_numpy(np.stack(cols[0])).permute(0, 3, 1, 2).float() / 255.0
        t = torch.from_numpy(np.stack(cols[1]))[:, None].float() / 255.0
        v = torch.from_numpy(np.stack(cols[2]))[:, None].float()
        if self.teachers is None:
            return x, t, v
        return x, t, v, torch.from_numpy(np.stack(cols[3]))[:, None].float() / 255.0
