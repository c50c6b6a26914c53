"""Guard clauses shared by every filter (one place, one message style).

Every parameter of every filter has a documented range, checked before any work with one of
the helpers below; a violation is a ``ValueError`` that names the parameter, the expected
range and the value that came in, e.g. ``sigma_c must be in (0, 64], got 1000000.0``.

Project-wide bounds (pixels unless said otherwise):

* :data:`SIGMA_MAX` = 64 px for every Gaussian scale (``sigma``, ``sigma_c``, ``sigma_m``,
  ``pre_sigma``, ``etf_sigma``, ``tone_blur``, ...): a kernel radius of ``ceil(3 sigma)`` is
  then at most 192 px, so no scale can make even a small photo allocate gigabytes or run for
  minutes.
* :data:`KERNEL_MAX` = 1537 px: the largest Gaussian kernel (``2 ceil(3 sigma) + 1``) any
  filter builds, also for derived scales such as XDoG's outer ``k * sigma``.
* :data:`SEED_MAX` = 2**63 - 1: seeds are integers in ``[0, SEED_MAX]`` (what NumPy and torch
  both accept) or a ``numpy.random.Generator``.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_image", "check_positive", "check_in", "check_range", "check_int", "check_sigma",
           "check_seed", "check_bool", "check_weights", "check_number", "as_gray", "check_gray",
           "gaussian_ksize",
           "SIGMA_MAX", "KERNEL_MAX", "SEED_MAX"]

#: largest Gaussian scale (standard deviation) any filter parameter may take, pixels
SIGMA_MAX = 64.0
#: largest Gaussian kernel side (2 ceil(3 sigma) + 1) any filter builds, pixels
KERNEL_MAX = 1537
#: largest integer seed
SEED_MAX = 2**63 - 1


def check_image(image, *, name: str = "image", channels=(1, 3)) -> np.ndarray:
    """Validate an image array against the project contract and return it as float32.

    Accepts shape (H, W) (if 1 is in ``channels``) or (H, W, C) for C in ``channels`` (an
    (H, W, 1) array counts as (H, W)), finite values in [0, 1]. Integer arrays are rejected
    (convert with :func:`sketchcore.load_image` or divide by the dtype's maximum first).
    """
    image, _ = _validated(image, name, channels)
    return np.clip(image, 0.0, 1.0)


def _validated(image, name: str, channels) -> tuple[np.ndarray, bool]:
    """:func:`check_image`'s checks: (the image as float32, not yet clipped; whether it is
    already in [0, 1], so that clipping would change nothing)."""
    if not isinstance(image, np.ndarray):
        raise TypeError(f"{name} must be a numpy.ndarray, got {type(image).__name__}")
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[..., 0]
    forms = (["(H, W)"] if 1 in channels else []) + [f"(H, W, {c})" for c in channels if c != 1]
    shapes = forms[0] if len(forms) == 1 else ", ".join(forms[:-1]) + " or " + forms[-1]
    ok = (image.ndim == 2 and 1 in channels) or (image.ndim == 3 and image.shape[2] in channels
                                                 and image.shape[2] != 1)
    if not ok:
        raise ValueError(f"{name} must have shape {shapes}, got {image.shape}")
    if image.shape[0] < 1 or image.shape[1] < 1:
        raise ValueError(f"{name} must not be empty, got shape {image.shape}")
    if not np.issubdtype(image.dtype, np.floating):
        raise TypeError(
            f"{name} must be a float array with values in [0, 1], got dtype {image.dtype}; "
            "use sketchify.load_image() or divide by the dtype maximum"
        )
    image = image.astype(np.float32, copy=False)
    # min and max propagate NaN and keep an infinity: one finiteness test on two numbers
    # instead of a pass of its own over the image
    lo, hi = float(image.min()), float(image.max())
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ValueError(f"{name} contains NaN or infinite values")
    if lo < -1e-4 or hi > 1 + 1e-4:
        raise ValueError(f"{name} values must lie in [0, 1], got range [{lo:.4g}, {hi:.4g}]")
    return image, 0.0 <= lo and hi <= 1.0


def check_gray(image, *, name: str = "image") -> np.ndarray:
    """:func:`check_image` then :func:`as_gray`, a new float32 (H, W) array: the same values,
    without the clipped copy of an RGB image that is already in [0, 1] (the luma is new)."""
    image, in_range = _validated(image, name, (1, 3))
    if image.ndim == 3 and in_range:  # clipping would change nothing; the luma is a new array
        return as_gray(image)
    return as_gray(np.clip(image, 0.0, 1.0))


def _fmt(x) -> str:
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def _interval(lo, hi, lo_open: bool, hi_open: bool) -> str:
    return f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"


def check_range(value, name: str, lo: float, hi: float, *, lo_open: bool = False,
                hi_open: bool = False) -> float:
    """A finite real number in the interval from ``lo`` to ``hi`` (closed unless ``*_open``);
    returns it as float. Booleans, strings, NaN and infinities are refused."""
    rng = _interval(lo, hi, lo_open, hi_open)
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number in {rng}, got {value!r}")
    if value < lo or value > hi or (lo_open and value == lo) or (hi_open and value == hi):
        raise ValueError(f"{name} must be in {rng}, got {value!r}")
    return float(value)


def check_number(value, name: str) -> float:
    """Any finite real number (a threshold or weight without a natural bound)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def check_positive(value, name: str, *, allow_zero: bool = False, hi: float | None = None) -> float:
    """A finite number ``> 0`` (``>= 0`` with ``allow_zero``), at most ``hi`` if given."""
    if hi is not None:
        return check_range(value, name, 0.0, hi, lo_open=not allow_zero)
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound}, got {value!r}")
    return float(value)


def check_sigma(value, name: str, *, allow_zero: bool = False) -> float:
    """A Gaussian scale in pixels: in ``(0, SIGMA_MAX]`` (``[0, SIGMA_MAX]`` with
    ``allow_zero``, where 0 means "no smoothing")."""
    return check_range(value, name, 0.0, SIGMA_MAX, lo_open=not allow_zero)


def gaussian_ksize(sigma: float, name: str = "sigma") -> int:
    """The kernel side ``2 ceil(3 sigma) + 1`` the filters use, refused above KERNEL_MAX."""
    ksize = 2 * int(np.ceil(3.0 * float(sigma))) + 1
    if ksize > KERNEL_MAX:
        raise ValueError(f"{name} = {sigma!r} gives a Gaussian kernel of {ksize} px; "
                         f"at most {KERNEL_MAX} px (sigma <= {(KERNEL_MAX - 1) / 6:g}) is allowed")
    return ksize


def check_int(value, name: str, lo: int, hi: int | None = None) -> int:
    """An integer (not a bool, not a float) in ``[lo, hi]`` (``>= lo`` when ``hi`` is None)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{name} must be an integer {rng}, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{name} must be {rng}, got {value!r}")
    return int(value)


def check_bool(value, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_seed(value, name: str = "seed", *, allow_generator: bool = True, allow_none: bool = False):
    """A seed: an integer in ``[0, SEED_MAX]`` (or a ``numpy.random.Generator`` where
    ``allow_generator``, or None where ``allow_none``). Returns it unchanged (ints as int)."""
    if allow_generator and isinstance(value, np.random.Generator):
        return value
    if allow_none and value is None:
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value <= SEED_MAX:
        extra = " or a numpy.random.Generator" if allow_generator else ""
        raise ValueError(f"{name} must be an integer in [0, 2**63 - 1]{extra}, got {value!r}")
    return int(value)


def check_weights(value, name: str = "weights", n: int = 3, hi: float = 1e6) -> np.ndarray:
    """``n`` finite non-negative numbers, each at most ``hi``, with a positive sum."""
    try:
        w = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        w = None
    if (w is None or w.shape != (n,) or isinstance(value, (str, bytes)) or not np.all(np.isfinite(w))
            or np.any(w < 0) or np.any(w > hi) or w.sum() <= 0):
        raise ValueError(f"{name} must be {n} finite numbers in [0, {_fmt(hi)}] with a positive sum, "
                         f"got {value!r}")
    return w


def check_in(value, name: str, options) -> str:
    """One of a fixed set of (string) options."""
    try:
        ok = value in options and isinstance(value, type(next(iter(options))))
    except TypeError:  # unhashable or odd types
        ok = False
    if not ok:
        opts = ", ".join(repr(o) for o in options)
        raise ValueError(f"{name} must be one of {opts}, got {value!r}")
    return value


def as_gray(image: np.ndarray) -> np.ndarray:
    """Rec. 601 luma of an RGB image in [0, 1] (a gray image is returned unchanged)."""
    if image.ndim == 2:
        return image
    # element-wise (not ``image @ w``): BLAS gemv may split rows over threads, and then the
    # last bit of a pixel would depend on the thread count; this is the same on every run
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (np.float32(0.299) * r + np.float32(0.587) * g + np.float32(0.114) * b).astype(np.float32)
