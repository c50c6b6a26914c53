"""The memory model: how many bytes a stage needs for an image of a given size, and how many
the machine can give, checked before any work.

Every row of :data:`MEMORY_MODEL` is a straight line ``bytes ~ a + b * pixels`` fitted to the
peak resident memory (VmHWM, above the process's memory just before the call) that
``benchmarks/bench_memory.py`` measured, one subprocess per stage and size; the sizes each
row was measured at are in the row (docs/results.md, "Memory per style"). ``pixels`` is the
working size: after ``max_side`` downscaling. Painting is a row per stroke and canvas pixel
(``paint``: ``pixels`` = strokes x canvas pixels).

Decoding a file is counted apart (:func:`decode_bytes`): the decoder's own buffer at the
file's full size, plus the float32 arrays at the size it is converted at.

The available memory is ``psutil.virtual_memory().available`` where psutil is installed, else
``MemAvailable`` of ``/proc/meminfo``, lowered by a cgroup limit (containers) and by the
environment variable ``SKETCHIFY_MAX_MEMORY`` (bytes, or with a ``K`` / ``M`` / ``G``
suffix); where none can be read the check is skipped (:func:`available_memory` is None).
"""

from __future__ import annotations

import os
from typing import NamedTuple

from .errors import MemoryLimitError

__all__ = ["MemoryRow", "MEMORY_MODEL", "estimate_bytes", "decode_bytes", "available_memory",
           "check_memory", "check_stage", "MemoryLimitError", "format_bytes", "MEMORY_ENV"]

#: environment variable that caps the memory Sketchify plans with (e.g. ``4G``)
MEMORY_ENV = "SKETCHIFY_MAX_MEMORY"


class MemoryRow(NamedTuple):
    """One stage of the memory model: ``bytes ~ a + b * pixels``.

    Attributes:
        a: bytes that do not grow with the image (buffers, a network's activations' floor).
        b: bytes per working pixel (for ``paint``: per stroke and canvas pixel).
        measured: the sizes the line was fitted to, as text (e.g. ``"0.25, 1, 4 MP"``).
    """

    a: float
    b: float
    measured: str


#: stage -> :class:`MemoryRow`, measured by ``python benchmarks/bench_memory.py --write``
#: (the block between the markers is rewritten by that command).
# --- measured: begin ---
MEMORY_MODEL: dict[str, MemoryRow] = {
    "ink": MemoryRow(0, 105.2, "0.25, 1, 4 MP"),
    "pencil": MemoryRow(579584, 109.1, "0.25, 1, 4 MP"),
    "contour": MemoryRow(152235, 105.1, "0.25, 1, 4 MP"),
    "xdog": MemoryRow(0, 36.2, "0.25, 1, 4 MP"),
    "shaded": MemoryRow(178859, 105.0, "0.25, 1, 4 MP"),
    "learned": MemoryRow(482172239, 100.8, "0.25, 1, 4, 12 MP"),
    "learned-pencil": MemoryRow(716113183, 90.1, "0.25, 1, 4, 12 MP"),
    "trace": MemoryRow(0, 50.3, "0.25, 1, 4 MP"),
    "paint": MemoryRow(108153581, 11.4, "300x128, 1000x128, 1000x256, 3000x256 (strokes x canvas side)"),
    "render": MemoryRow(668684607, 5.3, "300x512, 1000x512, 1000x1024, 3000x1024 (strokes x output width)"),
}
# --- measured: end ---


def estimate_bytes(stage: str, pixels: int) -> int:
    """Estimated peak working memory (bytes) of ``stage`` on ``pixels`` working pixels.

    Args:
        stage: a key of :data:`MEMORY_MODEL` (a style name, ``"trace"`` or ``"paint"``).
        pixels: working pixels (H x W after ``max_side``; for ``paint`` strokes x canvas
            pixels), >= 0.

    Raises:
        ValueError: an unknown stage or a negative size.
    """
    if stage not in MEMORY_MODEL:
        raise ValueError(f"stage must be one of {', '.join(map(repr, MEMORY_MODEL))}, got {stage!r}")
    if pixels < 0:
        raise ValueError(f"pixels must be >= 0, got {pixels!r}")
    row = MEMORY_MODEL[stage]
    return int(max(0.0, row.a) + row.b * pixels)


#: bytes per pixel of Pillow's decoded buffer, by mode (RGB is stored as 4 bytes)
_NATIVE = {"1": 1, "L": 1, "P": 1, "I;16": 2, "I;16B": 2, "I;16L": 2, "I;16N": 2, "LA": 4, "PA": 4,
           "RGB": 4, "RGBA": 4, "RGBX": 4, "CMYK": 4, "YCbCr": 4, "LAB": 4, "HSV": 4, "I": 4, "F": 4}


def decode_bytes(width: int, height: int, *, mode: str = "RGB", out_width: int | None = None,
                 out_height: int | None = None, file_bytes: int = 0, rgb: bool = True) -> int:
    """Peak memory (bytes) of :func:`sketchcore.load_image` decoding a ``width`` x ``height``
    file of Pillow ``mode`` and converting it to float32 at ``out_width`` x ``out_height``
    (default: the full size).

    Counted: the file's bytes, Pillow's decoded buffer at full size (1 byte a pixel for
    1-bit / gray / palette, 4 for RGB), and at the converted size a float32 copy of every
    channel, its conversion temporary and, for ``rgb``, the (H, W, 3) float32 result.
    """
    full = int(width) * int(height)
    ow, oh = (width, height) if out_width is None else (out_width, out_height)
    out = int(ow) * int(oh)
    native = _NATIVE.get(mode, 4)
    channels = 1 if mode in ("1", "L", "I;16", "I;16B", "I;16L", "I;16N", "I", "F") else 3
    per_out = 4 * channels * 2 + (12 if rgb and channels == 1 else 0)
    if out < full:  # a downscaled decode: the reduced 8-bit copy and the resize's output
        per_out += native + 12
    return int(file_bytes) + full * native + out * per_out


def _parse_size(text: str) -> int | None:
    t = text.strip().upper().rstrip("B")
    mult = 1
    for suffix, m in (("K", 2**10), ("M", 2**20), ("G", 2**30), ("T", 2**40)):
        if t.endswith(suffix):
            t, mult = t[:-1], m
            break
    try:
        v = float(t) * mult
    except ValueError:
        return None
    return int(v) if v > 0 else None


def _cgroup_free() -> int | None:
    """Bytes left under this process's cgroup (v2 or v1) memory limit, None without one."""
    for limit_f, usage_f in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                             ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                              "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit_f) as f:
                lim = f.read().strip()
            if lim == "max" or int(lim) >= 2**60:
                return None
            with open(usage_f) as f:
                use = int(f.read().strip())
            return max(0, int(lim) - use)
        except (OSError, ValueError):
            continue
    return None


def available_memory() -> int | None:
    """Bytes the machine can give this process now, or None where no reading is possible.

    ``MemAvailable`` of ``/proc/meminfo`` (Linux), else ``psutil.virtual_memory().available``; the
    smaller of that, the room under a cgroup limit and ``SKETCHIFY_MAX_MEMORY``.
    """
    avail = None
    try:  # Linux: what psutil would read, without its import (a cold start pays for it)
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        avail = None
    if avail is None:
        try:
            import psutil

            avail = int(psutil.virtual_memory().available)
        except Exception:  # not installed, or no reading on this OS
            avail = None
    cg = _cgroup_free()
    if cg is not None:
        avail = cg if avail is None else min(avail, cg)
    cap = os.environ.get(MEMORY_ENV)
    if cap:
        c = _parse_size(cap)
        if c is not None:
            avail = c if avail is None else min(avail, c)
    return avail


def format_bytes(n: float) -> str:
    """``n`` bytes as GB with one decimal (MB below 1 GB), e.g. ``"19.3 GB"``."""
    if n >= 2**30:
        return f"{n / 2**30:.1f} GB"
    return f"{n / 2**20:.0f} MB"


def check_memory(need: int, *, what: str, path=None,
                 hint: str = "lower it with --max-side N (CLI) / max_side=N (Python)",
                 available: int | None = None) -> None:
    """Refuse work whose estimated peak memory ``need`` (bytes) is more than the machine can
    give (:func:`available_memory`, or ``available``); nothing is done where no reading is
    possible.

    Args:
        need: estimated bytes.
        what: the work, for the message (e.g. ``"style 'ink' at 15000x15000"``).
        path: the input file, named in the message (None for an array).
        hint: what lowers the need, in the caller's terms.

    Raises:
        MemoryLimitError: ``need`` > available; the message names the file, both amounts and
            ``hint``.
    """
    avail = available_memory() if available is None else available
    if avail is None or need <= avail:
        return
    raise MemoryLimitError(path, f"{what} needs about {format_bytes(need)} of memory, more than the "
                                 f"{format_bytes(avail)} available; {hint}", need=need, available=avail)


def check_stage(stage: str, pixels: int, *, what: str | None = None, path=None,
                hint: str = "lower it with --max-side N (CLI) / max_side=N (Python)") -> int:
    """:func:`check_memory` of :func:`estimate_bytes` ``(stage, pixels)``; returns the estimate.

    Args:
        stage: a key of :data:`MEMORY_MODEL`.
        pixels: working pixels (after ``max_side``; for ``paint`` strokes x canvas pixels).
        what: the work, for the message (default: the stage and the pixel count).
        path: the input file (None for an array).
        hint: what lowers the need, in the caller's terms.

    Raises:
        MemoryLimitError: the estimate is more than is available.
    """
    need = estimate_bytes(stage, pixels)
    check_memory(need, what=what or f"the {stage!r} stage on {pixels / 1e6:.3g} MP", path=path, hint=hint)
    return need
