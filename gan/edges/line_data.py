"""The line head's data and scores: the artists' line target of a sketch
(:func:`line_target`), the CUFS faces split into training and held-apart pairs
(:func:`cufs_faces`), BSDS500 crops with faces pasted in at every size (:class:`LineAugmenter`),
and the edge F of a drawing against the artists on the held-apart pairs
(:func:`held_apart_scores`, :func:`score_held_apart`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import torch

__all__ = ["line_target", "cufs_faces", "photo_jitter", "LineAugmenter", "held_apart_scores", "score_held_apart"]


def line_target(sketch: np.ndarray, *, sigma: float = 6.0, contrast: float = 0.12) -> np.ndarray:
    """Artist-line ink (H, W) float32 in [0, 1] of a sketch's grey (H, W) in [0, 1] (paper = 1):
    how much darker each pixel is than the paper around it, ``clip((blur_sigma(g) - g) /
    contrast, 0, 1)``. Outlines, features and hair strands come out near 1; shading, which is
    as dark as its surroundings, near 0.

    Example:
        >>> g = np.ones((40, 40), np.float32); g[20, 5:35] = 0.3
        >>> t = line_target(g)
        >>> bool(t[20, 20] > 0.9), bool(t[5, 5] == 0)
        (True, True)
    """
    import cv2

    g = np.asarray(sketch, np.float32)
    if g.ndim != 2:
        raise ValueError(f"sketch must be (H, W) grey, got shape {g.shape}")
    if not (sigma > 0 and contrast > 0):
        raise ValueError(f"sigma and contrast must be > 0, got {sigma!r}, {contrast!r}")
    bg = cv2.GaussianBlur(g, (0, 0), float(sigma), borderType=cv2.BORDER_REFLECT)
    return np.clip((bg - g) / float(contrast), 0, 1).astype(np.float32)


def cufs_faces(cfg):
    """{subset name: (train pairs, held-apart pairs)} of the CUFS-layout roots of ``cfg.roots()``;
    each pair (name, photo uint8 RGB, sketch uint8 grey), the held-apart ones a seeded
    ``cfg.holdout_frac`` of the subset (:func:`gan.cufs_holdout`, seed ``cfg.seed``)."""
    from ..datasets import cufs_holdout, cufs_pairs

    out = {}
    for root in cfg.roots():
        hold = cufs_holdout(root, cfg.holdout_frac, cfg.seed)
        parts = {}
        for part in ("train", "val"):
            ps = cufs_pairs(root, part, hold, cfg.seed) if (part == "train" or hold) else []
            parts[part] = [(p.name, np.round(p.photo * 255).astype(np.uint8),
                            np.round((1 - p.tone) * 255).astype(np.uint8)) for p in ps]
        out[Path(root).name] = (parts["train"], parts["val"])
    return out


def photo_jitter(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The photometric jitter of the line head's crops (float32 RGB (H, W, 3) in [0, 1]):
    contrast, brightness, colour balance, saturation (grey 15% of the time) and gamma."""
    x = x * float(rng.uniform(0.7, 1.3)) + float(rng.uniform(-0.15, 0.15))  # contrast, brightness
    x = x * rng.uniform(0.92, 1.08, size=3).astype(np.float32)                  # colour balance
    gray = x.mean(-1, keepdims=True)
    sat = 0.0 if rng.random() < 0.15 else float(rng.uniform(0.5, 1.3))
    x = gray + sat * (x - gray)
    x = np.clip(x, 0, 1) ** float(math.exp(rng.uniform(-0.35, 0.35)))         # gamma
    return np.clip(x, 0, 1).astype(np.float32)


class LineAugmenter:
    """Crops of BSDS500 photos with CUFS faces pasted in at every size: (photo, target, valid).

    ``cfg`` (a :class:`gan.LineTrainConfig`) gives the crop, the faces' widths, rotation, the
    line target's ``sigma`` / ``contrast`` and ``eta``, the consensus that makes a BSDS pixel an
    edge."""

    def __init__(self, faces, bsds, cfg):
        self.faces, self.cfg = faces, cfg
        self.bsds = []  # (photo uint8, consensus float32)
        for img, anns in bsds:
            self.bsds.append((img, np.mean([a > 0 for a in anns], 0).astype(np.float32)))

    def _background(self, rng):
        import cv2

        c, cfg = self.cfg.crop, self.cfg
        img, cons = self.bsds[int(rng.integers(len(self.bsds)))]
        s = float(rng.uniform(0.6, 1.2))
        h, w = cons.shape
        size = (max(c, round(w * s)), max(c, round(h * s)))
        im = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
        cs = cv2.resize(cons, size, interpolation=cv2.INTER_LINEAR)
        y0, x0 = int(rng.integers(size[1] - c + 1)), int(rng.integers(size[0] - c + 1))
        im, cs = im[y0:y0 + c, x0:x0 + c].astype(np.float32) / 255, cs[y0:y0 + c, x0:x0 + c]
        target = (cs >= cfg.eta).astype(np.float32)
        valid = ((cs >= cfg.eta) | (cs <= 0.01)).astype(np.float32)
        return im, target, valid

    def _face(self, photo, target, valid, rng):
        import cv2

        c, cfg = self.cfg.crop, self.cfg
        _, ph, sk = self.faces[int(rng.integers(len(self.faces)))]
        h, w = sk.shape
        face_w = 0.6 * w  # the CUFS faces fill about 60% of the width
        lo, hi = math.log(cfg.face_min / face_w), math.log(cfg.face_max / face_w)
        s = math.exp(rng.uniform(lo, hi))
        ang = float(rng.uniform(-cfg.rotate, cfg.rotate))
        redraw = getattr(cfg, "redraw_frac", 0.0) > 0 and rng.random() < cfg.redraw_frac
        if redraw:  # a small face (its target taken there), enlarged as the face redraw enlarges it
            small = min(cfg.face_max, cfg.redraw_width / 1.25)
            lo, hi = math.log(min(cfg.face_min, small) / face_w), math.log(small / face_w)
            s = math.exp(rng.uniform(lo, hi))
        nw, nh = max(8, round(w * s)), max(8, round(h * s))
        interp = cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR
        p = cv2.resize(ph, (nw, nh), interpolation=interp).astype(np.float32) / 255
        g = cv2.resize(sk, (nw, nh), interpolation=interp).astype(np.float32) / 255
        t = line_target(g, sigma=max(2.0, cfg.sigma * s), contrast=cfg.contrast)
        if redraw:
            up = min(4.0, max(1.0, cfg.redraw_width / (face_w * s)))
            nw, nh = max(8, round(nw * up)), max(8, round(nh * up))
            p = np.clip(cv2.resize(p, (nw, nh), interpolation=cv2.INTER_CUBIC), 0, 1)
            t = cv2.resize(t, (nw, nh), interpolation=cv2.INTER_LINEAR)
        m = np.ones((nh, nw), np.float32)
        if ang:
            rot = cv2.getRotationMatrix2D((nw / 2, nh / 2), ang, 1.0)
            p = cv2.warpAffine(p, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            t = cv2.warpAffine(t, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            m = cv2.warpAffine(m, rot, (nw, nh), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT)
        if rng.random() < 0.5:
            p, t, m = p[:, ::-1], t[:, ::-1], m[:, ::-1]
        # where the pasted image lands in the crop: a random offset that keeps them overlapping
        oy = int(rng.integers(-(nh - min(nh, c) // 2), c - min(nh, c) // 2 + 1))
        ox = int(rng.integers(-(nw - min(nw, c) // 2), c - min(nw, c) // 2 + 1))
        ys, xs = slice(max(0, oy), min(c, oy + nh)), slice(max(0, ox), min(c, ox + nw))
        sy, sx = slice(ys.start - oy, ys.stop - oy), slice(xs.start - ox, xs.stop - ox)
        mm = m[sy, sx] > 0.5
        region = np.zeros((c, c), bool)
        region[ys, xs] = mm
        photo[ys, xs][mm] = p[sy, sx][mm]
        target[ys, xs][mm] = t[sy, sx][mm]
        valid[ys, xs][mm] = 1.0
        # the pasted edge is a photo edge nobody drew: ignore a 3 px band around it (inside the crop)
        band = cv2.morphologyEx(region.astype(np.uint8), cv2.MORPH_GRADIENT, np.ones((7, 7), np.uint8)) > 0
        edge = np.zeros((c, c), bool)
        edge[1:-1, 1:-1] = True  # the crop's own border is not a seam
        valid[band & edge] = 0.0
        return photo, target, valid

    def sample(self, rng: np.random.Generator):
        photo, target, valid = self._background(rng)
        photo, target, valid = photo.copy(), target.copy(), valid.copy()
        if self.faces and rng.random() < self.cfg.face_frac:
            photo, target, valid = self._face(photo, target, valid, rng)
        if rng.random() < 0.5:
            photo, target, valid = photo[:, ::-1], target[:, ::-1], valid[:, ::-1]
        return photo_jitter(photo, rng), np.ascontiguousarray(target), np.ascontiguousarray(valid)

    def batch(self, n: int, rng: np.random.Generator):
        cols = list(zip(*(self.sample(rng) for _ in range(n))))
        x = torch.from_numpy(np.stack(cols[0])).permute(0, 3, 1, 2).contiguous()
        t = torch.from_numpy(np.stack(cols[1]))[:, None]
        v = torch.from_numpy(np.stack(cols[2]))[:, None]
        return x, t, v


def held_apart_scores(held: dict, drawing, *, scales=(1.0, 0.5)) -> dict:
    """Mean edge F (:func:`sketchcore.metrics.edge_f`, ``evaluation.cufs``'s measure) of
    ``drawing(photo, scale) -> grey (H, W)`` (paper = 1) against the artist on the held-apart
    pairs, per ``"subset@scale"`` (photo and sketch resized by the scale first) and their mean."""
    import cv2

    from sketchcore.metrics import edge_f

    out = {}
    for name, pairs in held.items():
        for s in scales:
            fs = []
            for _, ph, sk in pairs:
                photo, sketch = ph.astype(np.float32) / 255, sk.astype(np.float32) / 255
                if s != 1:
                    size = (round(photo.shape[1] * s), round(photo.shape[0] * s))
                    photo = cv2.resize(photo, size, interpolation=cv2.INTER_AREA)
                    sketch = cv2.resize(sketch, size, interpolation=cv2.INTER_AREA)
                fs.append(edge_f(drawing(photo, s), sketch))
            out[f"{name}@{s:g}"] = round(float(np.mean(fs)), 4) if fs else None
    vals = [v for v in out.values() if v is not None]
    out["mean"] = round(float(np.mean(vals)), 4) if vals else None
    return out


def score_held_apart(net, held: dict, *, low: float = 0.2, high: float = 0.5, scales=(1.0, 0.5)) -> dict:
    """:func:`held_apart_scores` of the line map drawn by :func:`filters.draw_lines`."""
    from filters import draw_lines

    from .predict import predict_heads

    def drawing(photo, s):
        prob = predict_heads(net, photo, want=("lines",))["lines"]
        return 1.0 - draw_lines(prob, low=low, high=high, gap=6.0, min_length=10.0 * s, width=1.0)
    return held_apart_scores(held, drawing, scales=scales)
