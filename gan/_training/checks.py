"""The checks of config fields, for the configs' ``__post_init__``: each raises a ValueError
that names the field, the rule and the value (``steps must be >= 1, got 0``)."""

from __future__ import annotations

import math

__all__ = ["require_at_least", "require_positive", "require_in_range", "require_choice"]


def require_at_least(cfg, names, lo: int = 1) -> None:
    """Each field in ``names`` of ``cfg`` is a whole number >= ``lo``."""
    for k in names:
        v = getattr(cfg, k)
        if int(v) < lo:
            raise ValueError(f"{k} must be >= {lo}, got {v!r}")


def require_positive(cfg, names, *, allow_zero: bool = False) -> None:
    """Each field in ``names`` is a finite number > 0 (>= 0 with ``allow_zero``)."""
    for k in names:
        v = float(getattr(cfg, k))
        if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
            raise ValueError(f"{k} must be a finite number {'>= 0' if allow_zero else '> 0'}, got {v!r}")


def require_in_range(cfg, names, lo: float = 0.0, hi: float = 1.0, *, hi_open: bool = False) -> None:
    """Each field in ``names`` is a finite number in [lo, hi] ([lo, hi) with ``hi_open``)."""
    for k in names:
        v = float(getattr(cfg, k))
        if not (math.isfinite(v) and lo <= v and (v < hi if hi_open else v <= hi)):
            raise ValueError(f"{k} must be in [{lo:g}, {hi:g}{')' if hi_open else ']'}, got {v!r}")


def require_choice(cfg, name: str, choices) -> None:
    """The field ``name`` is one of ``choices``."""
    v = getattr(cfg, name)
    if v not in tuple(choices):
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}; got {v!r}")
