"""Guard clauses shared by every filter (one place, one message style)."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_image", "check_positive", "check_in", "check_range", "as_gray"]


def check_image(image, *, name: str = "image", channels=(1, 3)) -> np.ndarray:
    """Validate an image array against the project contract and return it as float32.

    Accepts shape (H, W) or (H, W, 3), values in [0, 1]. Integer arrays are rejected
    (convert with :func:`sketchify.load_image` or divide by the dtype's maximum first).
    """
    if not isinstance(image, np.ndarray):
        raise TypeError(f"{name} must be a numpy.ndarray, got {type(image).__name__}")
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[..., 0]
    if image.ndim == 2:
        if 1 not in channels:
            raise ValueError(f"{name} must have shape (H, W, 3), got {image.shape}")
    elif image.ndim == 3:
        if image.shape[2] not in channels or image.shape[2] == 1:
            raise ValueError(f"{name} must have shape (H, W) or (H, W, 3), got {image.shape}")
    else:
        raise ValueError(f"{name} must have shape (H, W) or (H, W, 3), got {image.shape}")
    if image.shape[0] < 1 or image.shape[1] < 1:
        raise ValueError(f"{name} must not be empty, got shape {image.shape}")
    if not np.issubdtype(image.dtype, np.floating):
        raise TypeError(
            f"{name} must be a float array with values in [0, 1], got dtype {image.dtype}; "
            "use sketchify.load_image() or divide by the dtype maximum"
        )
    image = image.astype(np.float32, copy=False)
    if not np.all(np.isfinite(image)):
        raise ValueError(f"{name} contains NaN or infinite values")
    lo, hi = float(image.min()), float(image.max())
    if lo < -1e-4 or hi > 1 + 1e-4:
        raise ValueError(f"{name} values must lie in [0, 1], got range [{lo:.4g}, {hi:.4g}]")
    return np.clip(image, 0.0, 1.0)


def check_positive(value, name: str, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound}, got {value!r}")
    return float(value)


def check_range(value, name: str, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    return float(value)


def check_int(value, name: str, lo: int, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{name} must be {rng}, got {value!r}")
    return int(value)


def check_in(value, name: str, options) -> str:
    if value not in options:
        opts = ", ".join(repr(o) for o in options)
        raise ValueError(f"{name} must be one of {opts}, got {value!r}")
    return value


def as_gray(image: np.ndarray) -> np.ndarray:
    """Rec. 601 luma of an RGB image in [0, 1] (a gray image is returned unchanged)."""
    if image.ndim == 2:
        return image
    return (image @ np.array([0.299, 0.587, 0.114], dtype=np.float32)).astype(np.float32)
