"""The learning-rate schedule of the outline, line and end-to-end trainers."""

from __future__ import annotations

import math

__all__ = ["warmup_cosine", "lr_at"]


def warmup_cosine(step: int, *, lr: float, lr_min: float, warmup: int, steps: int, start: int = 0) -> float:
    """The learning rate at ``step``: a linear warm-up over ``warmup`` steps from ``start``
    (``lr / warmup`` at its first step, ``lr`` at its last), then a cosine decay to ``lr_min``
    at ``steps``. ``start`` > 0 is a warm restart (SGDR, Loshchilov & Hutter 2017) of a
    resumed run; steps before it get the warm-up's first rate.

    Example:
        >>> [round(warmup_cosine(s, lr=1.0, lr_min=0.0, warmup=2, steps=6), 3) for s in range(7)]
        [0.5, 1.0, 1.0, 0.854, 0.5, 0.146, 0.0]
    """
    s = step - start
    if s < warmup:
        return lr * (max(s, 0) + 1) / warmup
    t = min(1.0, (s - warmup) / max(1, steps - start - warmup))
    return lr_min + 0.5 * (lr - lr_min) * (1 + math.cos(math.pi * t))


def lr_at(cfg, step: int) -> float:
    """:func:`warmup_cosine` with a trainer config's ``lr``, ``lr_min``, ``warmup`` and
    ``steps`` (and ``cycle_start``, the warm restart, where the config has one)."""
    return warmup_cosine(step, lr=cfg.lr, lr_min=cfg.lr_min, warmup=cfg.warmup, steps=cfg.steps,
                         start=getattr(cfg, "cycle_start", 0))
