"""A small timing harness: methods on the same images, round-robin, ratios to a baseline."""

from __future__ import annotations

import time
from typing import Callable, Mapping

import numpy as np

__all__ = ["time_methods", "format_ratios"]


def time_methods(methods: Mapping[str, Callable], images: Mapping[str, np.ndarray], *,
                 repeats: int = 3, warmup: int = 1) -> dict[str, dict[str, float]]:
    """Median wall time (s) of each method on each image.

    The methods run interleaved (method A, B, C, A, B, C, ...) so that a slow spell of a
    noisy machine lands on all of them alike; compare them through ratios measured in one run.

    Returns:
        ``{image_label: {method_name: median_seconds}}``.
    """
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats!r}")
    out: dict[str, dict[str, float]] = {}
    for label, img in images.items():
        for _ in range(warmup):
            for fn in methods.values():
                fn(img)
        times: dict[str, list[float]] = {m: [] for m in methods}
        for _ in range(repeats):
            for name, fn in methods.items():
                t0 = time.perf_counter()
                fn(img)
                times[name].append(time.perf_counter() - t0)
        out[label] = {m: float(np.median(t)) for m, t in times.items()}
    return out


def format_ratios(results: Mapping[str, Mapping[str, float]], baseline: str) -> str:
    """A Markdown table of times (ms) and ratios to ``baseline`` (ratio > 1 = slower)."""
    labels = list(results)
    methods = list(next(iter(results.values())))
    if baseline not in methods:
        raise ValueError(f"baseline must be one of {methods}, got {baseline!r}")
    head = "| method | " + " | ".join(f"{lab} ms | {lab} ×base" for lab in labels) + " |"
    sep = "|---|" + "---|---|" * len(labels)
    rows = [head, sep]
    for m in methods:
        cells = []
        for lab in labels:
            t = results[lab][m]
            cells.append(f"{t * 1e3:.1f} | {t / results[lab][baseline]:.2f}")
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(rows)
