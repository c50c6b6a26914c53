"""Peak memory per style and stage, the numbers behind :data:`sketchcore.memory.MEMORY_MODEL`.

Every (stage, size) runs in its own subprocess: it builds a photo of that many pixels
(scikit-image's astronaut, resized; 4:3), runs the stage once on a 64 px photo (models and
numba kernels loaded, caches filled), resets the kernel's peak-RSS counter
(``/proc/self/clear_refs``, Linux), runs the stage and reads the peak (``VmHWM``); the memory
the stage needed is that peak minus the resident memory just before the call. A straight line
``a + b * pixels`` is fitted through the sizes (least squares; where that gives a negative
``a``, the line through the origin that covers every point), and with ``--write`` the table
in ``sketchcore/memory.py`` is rewritten.

Stages: every style of :data:`sketchify.STYLES` (``sketchify.sketch``), ``trace``
(``sketchify.trace`` of the ink style's drawing of the photo), ``decode-1bit`` /
``decode-rgb`` (``sketchcore.load_image`` of a one-bit / RGB PNG, to check
:func:`sketchcore.memory.decode_bytes`), and ``paint`` (``sketchify.paint``, one step, at
several stroke counts and canvas sizes: ``pixels`` = strokes x canvas pixels) and ``render``
(``Painting.render`` at an output width: ``pixels`` = strokes x output pixels).

Usage::

    python benchmarks/bench_memory.py --mp 0.25 1 4 --write --json docs/memory.json
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAINT_CASES = ((300, 128), (1000, 128), (1000, 256), (3000, 256))
#: (strokes, output width) of the ``render`` stage (a painting drawn at print size)
RENDER_CASES = ((300, 512), (1000, 512), (1000, 1024), (3000, 1024))


def _status(key: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f"no {key} in /proc/self/status")


def _photo(pixels: int):
    import cv2
    import numpy as np
    from skimage import data

    w = max(1, round((pixels * 4 / 3) ** 0.5))
    h = max(1, round(pixels / w))
    img = cv2.resize(data.astronaut(), (w, h), interpolation=cv2.INTER_CUBIC)
    out = np.empty((h, w, 3), np.float32)
    np.multiply(img, np.float32(1 / 255), out=out, casting="unsafe")
    return out


def _job(stage: str, pixels: int, tmp: Path):
    """A zero-argument callable that runs ``stage`` on ``pixels`` pixels (inputs built here)."""
    import numpy as np

    import sketchify

    if stage == "paint":
        strokes, size = pixels
        img = _photo(size * size * 3 // 4)
        return lambda: sketchify.paint(img, strokes=strokes, size=size, steps=1)
    if stage == "render":
        strokes, width = pixels
        p = sketchify.paint(_photo(128 * 96), strokes=strokes, size=128, steps=0)
        return lambda: p.render(width)
    if stage == "trace":
        drawing = 1.0 - sketchify.sketch(_photo(pixels), style="ink").ink
        return lambda: sketchify.trace(drawing)
    if stage.startswith("decode-"):
        from PIL import Image

        w = max(1, round((pixels * 4 / 3) ** 0.5))
        h = max(1, round(pixels / w))
        f = tmp / f"{stage}-{pixels}.png"
        if stage == "decode-1bit":
            Image.new("1", (w, h), 1).save(f)
        else:
            Image.fromarray((_photo(pixels) * 255).astype(np.uint8)).save(f, compress_level=1)
        return lambda: sketchify.load_image(f)
    img = _photo(pixels)
    return lambda: sketchify.sketch(img, style=stage)


def child(stage: str, pixels, tmp: Path) -> dict:
    import gc

    warm = _job(stage, (16, 32) if stage in ("paint", "render") else 64 * 48, tmp)
    warm()
    run = _job(stage, pixels, tmp)
    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # reset VmHWM to the current RSS
    base = _status("VmRSS")
    t0 = time.perf_counter()
    run()
    sec = time.perf_counter() - t0
    peak = _status("VmHWM")
    return {"stage": stage, "pixels": pixels, "bytes": peak - base, "seconds": round(sec, 2)}


def measure(stage: str, pixels, tmp: Path, timeout: float) -> dict | None:
    cmd = [sys.executable, __file__, "--child", stage, json.dumps(pixels), "--tmp", str(tmp)]
    env = {**os.environ, "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        print(f"  {stage} {pixels}: over {timeout:.0f} s, skipped", flush=True)
        return None
    if r.returncode != 0:
        print(f"  {stage} {pixels}: failed\n{r.stderr[-2000:]}", flush=True)
        return None
    res = json.loads(r.stdout.strip().splitlines()[-1])
    print(f"  {stage:15s} {str(pixels):>12s}  {res['bytes'] / 2**20:9.1f} MiB  {res['seconds']:7.1f} s", flush=True)
    return res


def fit(points) -> tuple[float, float]:
    """Least-squares ``a + b x`` through (x, y); one point: a line through the origin."""
    if len(points) == 1:
        x, y = points[0]
        return 0.0, y / x
    n = len(points)
    mx = sum(x for x, _ in points) / n
    my = sum(y for _, y in points) / n
    sxx = sum((x - mx) ** 2 for x, _ in points)
    b = sum((x - mx) * (y - my) for x, y in points) / sxx
    a = my - b * mx
    if a < 0:  # no negative floor: the line through the origin that covers every point
        a, b = 0.0, max(y / x for x, y in points)
    return a, b


def _mp(x: float) -> str:
    return f"{x:g}"


def write_model(rows: dict, path: Path) -> None:
    """Rewrite the measured block of ``path`` with ``rows``; the stages not measured this time
    keep their rows (so ``--stages learned --write`` updates one row)."""
    from sketchcore.memory import MEMORY_MODEL

    src = path.read_text(encoding="utf-8")
    rows = {**{k: (r.a, r.b, r.measured) for k, r in MEMORY_MODEL.items()}, **rows}
    lines = ["# --- measured: begin ---", "MEMORY_MODEL: dict[str, MemoryRow] = {"]
    for stage, (a, b, measured) in rows.items():
        lines.append(f'    "{stage}": MemoryRow({a:.0f}, {b:.1f}, "{measured}"),')
    lines += ["}", "# --- measured: end ---"]
    new = re.sub(r"# --- measured: begin ---.*?# --- measured: end ---", "\n".join(lines), src, flags=re.S)
    path.write_text(new, encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--child", nargs=2, metavar=("STAGE", "PIXELS"), help=argparse.SUPPRESS)
    ap.add_argument("--tmp", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--mp", type=float, nargs="+", default=[0.25, 1.0, 4.0], help="sizes, megapixels")
    ap.add_argument("--stages", nargs="+", default=None, help="default: every style, trace, decode-*, paint")
    ap.add_argument("--timeout", type=float, default=600, help="seconds per measurement")
    ap.add_argument("--write", action="store_true", help="rewrite the table in sketchcore/memory.py")
    ap.add_argument("--json", default=None, help="write every measurement here")
    a = ap.parse_args(argv)
    if a.child:
        stage, pixels = a.child[0], json.loads(a.child[1])
        print(json.dumps(child(stage, tuple(pixels) if isinstance(pixels, list) else pixels, Path(a.tmp))))
        return 0
    import tempfile

    import sketchify

    stages = a.stages or [*sketchify.STYLES, "trace", "decode-1bit", "decode-rgb", "paint", "render"]
    results, rows = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for stage in stages:
            cases = ([list(c) for c in PAINT_CASES] if stage == "paint"
                     else [list(c) for c in RENDER_CASES] if stage == "render"
                     else [int(round(m * 1e6)) for m in a.mp])
            pts, sizes = [], []
            for px in cases:
                r = measure(stage, px, Path(tmp), a.timeout)
                if r is None:
                    continue
                results.append(r)
                x = px[0] * px[1] * (px[1] * 3 // 4) if stage in ("paint", "render") else px
                pts.append((x, r["bytes"]))
                sizes.append(f"{px[0]}x{px[1]}" if stage in ("paint", "render") else _mp(px / 1e6))
            if pts:
                fa, fb = fit(pts)
                unit = {"paint": " (strokes x canvas side)", "render": " (strokes x output width)"}.get(stage, " MP")
                rows[stage] = (fa, fb, ", ".join(sizes) + unit)
                print(f"{stage:15s} a = {fa / 2**20:8.1f} MiB  b = {fb:8.1f} bytes/px   ({rows[stage][2]})", flush=True)
    if a.json:
        Path(a.json).write_text(json.dumps({"results": results, "rows": rows}, indent=1) + "\n")
    if a.write:
        model = {k: v for k, v in rows.items() if not k.startswith("decode-")}
        write_model(model, ROOT / "sketchcore" / "memory.py")
        print("wrote sketchcore/memory.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
