"""Where the time goes: every style end to end, stage by stage, at 0.25 / 1 / 4 / 12 MP, with the
peak memory beside the time, in one process (the ratios are what to read: this machine is noisy).

    python benchmarks/profile_stages.py --styles ink learned --mp 0.25 1 4 12 --threads 2
    python benchmarks/profile_stages.py --styles ink xdog pencil learned learned-pencil --mp 0.25 1 --json out.json

For each style and size a JPEG of scikit-image's astronaut at that size (bicubic, a little
noise so that no two sizes share a cache) is written once; then ``sketchify.sketch`` (raster)
and ``sketchify.vectorize`` + ``to_svg`` (SVG) run on the file, timed stage by stage by
wrapping the functions each stage is:

* ``load``: :func:`sketchcore.load_image` (decode, convert, the working size);
* ``faces``: :func:`filters.find_faces`; ``network``: :func:`gan.predict_heads`;
  ``drawing``: :func:`filters.draw_lines` (the learned styles' strokes and pen);
* ``style``: the style's own raster work (the rest of ``sketch``: Stage A filters, tone, texture);
* ``trace`` / ``fit``: :func:`vectorize.trace_paths` / :func:`vectorize.fit_paths`;
  ``order``: :func:`vectorize.order_chains` (the pen order); ``write``: the rest of ``to_svg``.

A stage called inside another is not counted twice (the inner one is taken out of the outer).
``cold`` is the first call in this process of each style (network load and numba/torch warm-up
included); ``warm`` the best of ``--repeats`` later calls. Peak memory is the process's peak
resident set (VmHWM) above its level before the first call of that style and size, read from
``/proc/self/status`` after resetting it (Linux; ``-`` elsewhere), so each row is its own peak.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

STAGES = ("load", "faces", "network", "drawing", "style", "trace", "fit", "order", "write")


class Timers:
    """Wall time per stage, inner stages taken out of the outer ones."""

    def __init__(self):
        self.t = defaultdict(float)
        self.stack: list[list] = []

    def wrap(self, stage, fn):
        def timed(*a, **k):
            self.stack.append([stage, 0.0])
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                dt = time.perf_counter() - t0
                _, inner = self.stack.pop()
                self.t[stage] += dt - inner
                if self.stack:
                    self.stack[-1][1] += dt

        timed.__wrapped__ = fn
        return timed

    def reset(self):
        self.t.clear()


def _patch(timers: Timers) -> None:
    """Wrap the function of each stage where the pipeline looks it up: the module that defines
    the public entry point (found through the public name, ``sys.modules[f.__module__]``)."""
    import filters
    import gan
    import sketchcore
    import vectorize

    def home(fn):
        return sys.modules[fn.__module__]

    for mod in (sketchcore, home(sketchcore.load_image)):
        mod.load_image = timers.wrap("load", mod.load_image)
    filters.find_faces = timers.wrap("faces", filters.find_faces)
    filters.draw_lines = timers.wrap("drawing", filters.draw_lines)
    for det in (gan.EdgeDetector, gan.OnnxEdgeDetector):  # the styles call det.heads, either runtime
        det.heads = timers.wrap("network", det.heads)
    api = home(vectorize.vectorize_ink)
    api.trace_paths = timers.wrap("trace", api.trace_paths)
    api.fit_paths = timers.wrap("fit", api.fit_paths)
    svg = home(vectorize.to_svg)
    svg.order_chains = timers.wrap("order", svg.order_chains)
    vectorize.to_svg = svg.to_svg = timers.wrap("write", svg.to_svg)


def _peak_reset() -> int | None:
    """Reset the peak RSS counter (Linux: write 5 to clear_refs) and return the current RSS."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return _status("VmRSS")
    except OSError:
        return None


def _status(key: str) -> int | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def write_photo(mp: float, seed: int, folder: Path) -> Path:
    """A 4:3 JPEG of scikit-image's astronaut at ``mp`` megapixels (a little seeded noise)."""
    import cv2
    from sketchify.demo import sample_photo

    img = sample_photo("astronaut")
    h, w = img.shape[:2]
    f = (mp * 1e6 / (h * w)) ** 0.5
    size = (max(16, round(w * f * 4 / 3)), max(16, round(h * f * 3 / 4)))  # 4:3, as phones take them
    big = cv2.resize(img, size, interpolation=cv2.INTER_CUBIC)
    rng = np.random.default_rng(seed)
    big = np.clip(big + rng.normal(0, 0.01, big.shape).astype(np.float32), 0, 1)
    path = folder / f"photo_{mp:g}mp.jpg"
    cv2.imwrite(str(path), cv2.cvtColor((big * 255 + 0.5).astype(np.uint8), cv2.COLOR_RGB2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, 92])
    return path


def _one(timers, style, path, kind, max_side):
    import sketchify
    from vectorize import to_svg

    timers.reset()
    t0 = time.perf_counter()
    if kind == "raster":
        sketchify.sketch(str(path), style=style, max_side=max_side)
    else:
        strokes, ink = sketchify.vectorize(str(path), style=style, max_side=max_side)
        to_svg(strokes, ink.shape[1], ink.shape[0])
    total = time.perf_counter() - t0
    stages = {k: timers.t.get(k, 0.0) for k in STAGES}
    stages["style"] = max(0.0, total - sum(v for k, v in stages.items() if k != "style"))
    return total, stages


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--styles", nargs="+", default=["ink", "xdog", "pencil", "learned", "learned-pencil"])
    ap.add_argument("--mp", nargs="+", type=float, default=[0.25, 1, 4, 12], help="megapixels")
    ap.add_argument("--kinds", nargs="+", default=["raster", "svg"], choices=["raster", "svg"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2, help="warm calls per row (the best is kept)")
    ap.add_argument("--max-side", type=int, default=None,
                    help="the working size (default: the CLI's default for huge photos)")
    ap.add_argument("--backend", default=None, choices=["auto", "onnx", "torch"],
                    help="the learned styles' network runtime (SKETCHIFY_BACKEND; default: its value, else auto)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    if a.backend is not None:
        os.environ["SKETCHIFY_BACKEND"] = a.backend

    import cv2
    import torch

    import gan
    import sketchify

    torch.set_num_threads(a.threads)
    cv2.setNumThreads(a.threads)
    timers = Timers()
    _patch(timers)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        paths = {mp: write_photo(mp, i, Path(tmp)) for i, mp in enumerate(a.mp)}
        for style in a.styles:
            cold_done = set()
            for mp in a.mp:
                for kind in a.kinds:
                    base = _peak_reset()
                    cold = None
                    if kind not in cold_done:
                        cold = _one(timers, style, paths[mp], kind, a.max_side)[0]
                        cold_done.add(kind)
                    best = None
                    for _ in range(a.repeats):
                        r = _one(timers, style, paths[mp], kind, a.max_side)
                        best = r if best is None or r[0] < best[0] else best
                    peak = _status("VmHWM")
                    row = dict(style=style, mp=mp, kind=kind, cold_s=cold, warm_s=best[0], stages=best[1],
                               peak_mib=None if base is None or peak is None else (peak - base) / 2**20)
                    rows.append(row)
                    print(json.dumps(row, default=lambda v: round(v, 4)), file=sys.stderr, flush=True)
    print(f"\n{platform.processor() or platform.machine()}, {a.threads} threads, sketchify "
          f"{getattr(sketchify, '__version__', '?')}; the learned styles' network on {gan.backend_of()}; "
          f"seconds (warm, best of {a.repeats}), peak MiB\n")
    print("| style | MP | kind | cold s | warm s | " + " | ".join(STAGES) + " | peak MiB |")
    print("|---|---|---|---|---|" + "---|" * len(STAGES) + "---|")
    for r in rows:
        st = " | ".join(f"{r['stages'][k]:.3f}" if r["stages"][k] >= 0.0005 else "-" for k in STAGES)
        cold = "-" if r["cold_s"] is None else f"{r['cold_s']:.2f}"
        pk = "-" if r["peak_mib"] is None else f"{r['peak_mib']:.0f}"
        print(f"| {r['style']} | {r['mp']:g} | {r['kind']} | {cold} | {r['warm_s']:.3f} | {st} | {pk} |")
    by = {(r["style"], r["kind"]): [] for r in rows}
    for r in rows:
        by[(r["style"], r["kind"])].append((r["mp"], r["warm_s"]))
    print("\nslope (seconds per MP, least squares over the sizes) and time(largest) / time(smallest) per pixel:")
    for (style, kind), pts in by.items():
        if len(pts) >= 2:
            x, y = np.array(pts).T
            slope = np.polyfit(x, y, 1)[0]
            lin = (y[-1] / x[-1]) / (y[0] / x[0])
            print(f"  {style:15s} {kind:6s} {slope:.3f} s/MP, per-pixel ratio {lin:.2f}")
    if a.json:
        from sketchcore import atomic_write_text

        atomic_write_text(a.json, json.dumps({"argv": sys.argv[1:], "threads": a.threads, "rows": rows},
                                             indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
