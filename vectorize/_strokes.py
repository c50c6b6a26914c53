"""The stroke set: N quadratic Bézier strokes with radius, opacity and colour."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["StrokeSet"]


def _arr(x, shape_tail, name, n=None):
    a = np.asarray(x, dtype=np.float32)
    if a.ndim != 1 + len(shape_tail) or tuple(a.shape[1:]) != tuple(shape_tail):
        raise ValueError(f"{name} must have shape (N, {', '.join(map(str, shape_tail))}), got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} has {a.shape[0]} rows, expected {n}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return a


@dataclass
class StrokeSet:
    """A set of N strokes (the contract of ``DESIGN.md``).

    Attributes:
        control: (N, 3, 2) float32 control points P0, P1, P2 of each quadratic Bézier, in
            pixels (x right, y down, origin at the image's top-left corner).
        radius: (N, 2) half-width at the start and end, pixels (> 0).
        opacity: (N, 2) opacity at the start and end, [0, 1].
        color: (N, 3) RGB in [0, 1].
        group: (N,) int64 chain id: consecutive strokes with the same id form one SVG path
            (a pen-down chain of segments). Not in the 13 painting parameters; an addition
            so that line art keeps its chains.
        layer: (N,) int64 plotter layer of each stroke (:data:`vectorize.LAYER_NAMES`: 1
            outlines, 2 fine detail, 3 hatching; 0 = not assigned, the SVG writer sorts
            unassigned chains into outlines or detail by length). One pen per layer.
    """

    control: np.ndarray
    radius: np.ndarray = None
    opacity: np.ndarray = None
    color: np.ndarray = None
    group: np.ndarray = None
    meta: dict = field(default_factory=dict)
    layer: np.ndarray = None

    def __post_init__(self):
        self.control = _arr(self.control, (3, 2), "control") if np.size(self.control) else \
            np.zeros((0, 3, 2), np.float32)
        n = self.control.shape[0]
        self.radius = np.ones((n, 2), np.float32) if self.radius is None else _arr(self.radius, (2,), "radius", n)
        self.opacity = np.ones((n, 2), np.float32) if self.opacity is None else _arr(self.opacity, (2,), "opacity", n)
        self.color = np.zeros((n, 3), np.float32) if self.color is None else _arr(self.color, (3,), "color", n)
        if self.group is None:
            self.group = np.arange(n, dtype=np.int64)
        else:
            self.group = np.asarray(self.group, dtype=np.int64)
            if self.group.shape != (n,):
                raise ValueError(f"group must have shape ({n},), got {self.group.shape}")
        if self.layer is None:
            self.layer = np.zeros(n, np.int64)
        else:
            self.layer = np.asarray(self.layer, dtype=np.int64)
            if self.layer.shape != (n,):
                raise ValueError(f"layer must have shape ({n},), got {self.layer.shape}")
        if np.any(self.radius < 0):
            raise ValueError("radius must be >= 0")

    def __len__(self) -> int:
        return int(self.control.shape[0])

    @classmethod
    def empty(cls) -> "StrokeSet":
        return cls(np.zeros((0, 3, 2), np.float32))

    @property
    def n_chains(self) -> int:
        if len(self) == 0:
            return 0
        return int(1 + np.count_nonzero(np.diff(self.group)))

    def chains(self) -> list[np.ndarray]:
        """Index arrays of the consecutive runs of equal ``group``."""
        if len(self) == 0:
            return []
        cut = np.flatnonzero(np.diff(self.group)) + 1
        return np.split(np.arange(len(self)), cut)

    def subset(self, idx) -> "StrokeSet":
        idx = np.asarray(idx)
        return StrokeSet(self.control[idx], self.radius[idx], self.opacity[idx], self.color[idx],
                         self.group[idx], dict(self.meta), self.layer[idx])

    @staticmethod
    def concat(sets) -> "StrokeSet":
        sets = [s for s in sets if len(s)]
        if not sets:
            return StrokeSet.empty()
        groups, off = [], 0
        for s in sets:
            groups.append(s.group - s.group.min() + off)
            off = int(groups[-1].max()) + 1
        return StrokeSet(np.concatenate([s.control for s in sets]),
                         np.concatenate([s.radius for s in sets]),
                         np.concatenate([s.opacity for s in sets]),
                         np.concatenate([s.color for s in sets]), np.concatenate(groups),
                         layer=np.concatenate([s.layer for s in sets]))

    # torch views ---------------------------------------------------------------------
    def to_torch(self, device=None, dtype=None, requires_grad: bool = False) -> dict:
        """Tensors ``control, radius, opacity, color`` (float32 unless ``dtype``)."""
        import torch

        dtype = dtype or torch.float32
        out = {}
        for k in ("control", "radius", "opacity", "color"):
            t = torch.as_tensor(getattr(self, k), dtype=dtype, device=device).clone()
            out[k] = t.requires_grad_(requires_grad)
        return out

    @classmethod
    def from_torch(cls, control, radius=None, opacity=None, color=None, group=None) -> "StrokeSet":
        def np_(t):
            return None if t is None else t.detach().cpu().numpy().astype(np.float32)

        return cls(np_(control), np_(radius), np_(opacity), np_(color), group)

    # npz round trip ------------------------------------------------------------------
    def save_npz(self, path, *, protect=()) -> Path:
        """Write the arrays to ``path`` (``.npz``, no extension added) atomically."""
        from sketchcore import atomic_write

        return atomic_write(path, lambda f: np.savez(f, control=self.control, radius=self.radius,
                                                     opacity=self.opacity, color=self.color,
                                                     group=self.group, layer=self.layer), protect=protect)

    @classmethod
    def load_npz(cls, path) -> "StrokeSet":
        with np.load(path) as z:
            layer = z["layer"] if "layer" in z.files else None
            return cls(z["control"], z["radius"], z["opacity"], z["color"], z["group"], layer=layer)

    # geometry ------------------------------------------------------------------------
    def lengths(self, samples: int = 16) -> np.ndarray:
        """Polyline length (N,) of each curve through ``samples`` points, px."""
        from .bezier import evaluate

        t = np.linspace(0, 1, samples, dtype=np.float32)[:, None]
        pts = evaluate(self.control[None], t)  # (S, N, 2)
        return np.linalg.norm(np.diff(pts, axis=0), axis=-1).sum(0)
