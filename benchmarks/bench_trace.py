"""Compare Sketchify's centerline tracer with potrace, autotrace -centerline and vtracer.

    python benchmarks/bench_trace.py --bsds ../shared/data/bsds500 --cufs ../shared/data/cufs_student \
        --n-bsds 20 --n-cufs 5 [--megapixels 0.25]

Inputs: the ``ink`` style (FDoG) line maps of BSDS500 *val* photos resized to ``--megapixels``,
and CUFS artist sketches (train split) thresholded. Every tracer gets the same binarized line
map (black ink on white). Each SVG is re-rendered with cairosvg at the input size and compared
with that map: IoU and symmetric mean chamfer distance (px), plus the number of paths and
Bézier/line segments, SVG bytes and wall time (outside tools include their process start).
Ratios are to autotrace centerline, measured in one run.
"""

from __future__ import annotations

import argparse
import io
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sketchify  # noqa: E402
import vectorize  # noqa: E402
from sketchify import load_image  # noqa: E402

_NUM = r"-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_ARGS = {"m": 2, "l": 2, "h": 1, "v": 1, "c": 6, "s": 4, "q": 4, "t": 2, "a": 7, "z": 0}


def count_paths_segments(svg: str) -> tuple[int, int]:
    """Number of <path> elements and of drawing segments (every L/H/V/C/S/Q/T/A, implicit
    repetitions included; a moveto's extra pairs count as lines)."""
    paths = re.findall(r'<path[^>]*\sd="([^"]*)"', svg)
    segs = 0
    for d in paths:
        for cmd, args in re.findall(r"([MmLlHhVvCcSsQqTtAaZz])([^MmLlHhVvCcSsQqTtAaZz]*)", d):
            n = len(re.findall(_NUM, args))
            k = _ARGS[cmd.lower()]
            if k == 0:
                continue
            reps = n // k
            segs += reps - 1 if cmd.lower() == "m" else reps
    return len(paths), segs


def render(svg: str, w: int, h: int) -> np.ndarray:
    """Re-render with cairosvg (it accepts potrace's pt-sized SVG, which resvg-py 0.5 rejects)."""
    import cairosvg
    from PIL import Image

    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=w, output_height=h,
                           background_color="#ffffff")
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L"), np.float32) / 255.0 < 0.5


def fidelity(mask: np.ndarray, ren: np.ndarray) -> tuple[float, float]:
    inter = float((mask & ren).sum())
    union = float((mask | ren).sum())
    if not ren.any() or not mask.any():
        return (1.0 if union == 0 else 0.0), float("inf") if union else 0.0
    dm = ndi.distance_transform_edt(~mask)
    dr = ndi.distance_transform_edt(~ren)
    return inter / union, float((dm[ren].mean() + dr[mask].mean()) / 2)


def run_sketchify(mask, tmp):
    strokes, ink = sketchify.trace((~mask).astype(np.float32), threshold=0.5)
    svg, _ = vectorize.to_svg(strokes, mask.shape[1], mask.shape[0])
    return svg


def run_potrace(mask, tmp):
    from PIL import Image

    src = Path(tmp) / "in.pbm"
    Image.fromarray(~mask).convert("1").save(src)
    out = Path(tmp) / "potrace.svg"
    subprocess.run(["potrace", "-s", "-o", str(out), str(src)], check=True, capture_output=True)
    return out.read_text()


def run_autotrace(mask, tmp):
    import autotrace

    rgb = np.repeat(np.where(mask, 0, 255).astype(np.uint8)[..., None], 3, axis=2)
    v = autotrace.Bitmap(rgb).trace(centerline=True, background_color=(255, 255, 255))
    return v.encode(autotrace.VectorFormat.SVG).decode()


def run_vtracer(mask, tmp):
    import vtracer
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.where(mask, 0, 255).astype(np.uint8)).convert("RGB").save(buf, format="PNG")
    return vtracer.convert_raw_image_to_svg(buf.getvalue(), img_format="png", colormode="binary",
                                            mode="spline")


TRACERS = {"sketchify": run_sketchify, "autotrace-centerline": run_autotrace,
           "potrace": run_potrace, "vtracer": run_vtracer}


def available():
    ok = {"sketchify": True, "potrace": shutil.which("potrace") is not None}
    for name, mod in (("autotrace-centerline", "autotrace"), ("vtracer", "vtracer")):
        try:
            __import__(mod)
            ok[name] = True
        except ImportError:
            ok[name] = False
    return ok


def inputs(a):
    import cv2

    out = []
    if a.bsds:
        imgs = sorted((Path(a.bsds) / "images" / "val").glob("*.jpg"))[: a.n_bsds]
        for p in imgs:
            img = load_image(p)
            s = np.sqrt(a.megapixels * 1e6 / (img.shape[0] * img.shape[1]))
            img = cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)),
                             interpolation=cv2.INTER_CUBIC).clip(0, 1)
            ink = sketchify.sketch(img, style="ink").ink
            out.append((f"bsds/{p.stem}", vectorize.binarize(ink)))
    if a.cufs:
        for p in sorted((Path(a.cufs) / "train" / "sketches").glob("*.jpg"))[: a.n_cufs]:
            g = load_image(p, mode="gray")
            out.append((f"cufs/{p.stem}", vectorize.binarize(1 - g, threshold=0.5)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bsds")
    ap.add_argument("--cufs")
    ap.add_argument("--n-bsds", type=int, default=20)
    ap.add_argument("--n-cufs", type=int, default=5)
    ap.add_argument("--megapixels", type=float, default=0.25)
    a = ap.parse_args()
    ok = available()
    for name, good in ok.items():
        if not good:
            print(f"skipped {name}: not installed", file=sys.stderr)
    data = inputs(a)
    if not data:
        sys.exit("give --bsds and/or --cufs")
    rows = {m: [] for m in TRACERS if ok[m]}
    with tempfile.TemporaryDirectory() as tmp:
        for label, mask in data:
            for m in rows:
                t0 = time.perf_counter()
                svg = TRACERS[m](mask, tmp)
                dt = time.perf_counter() - t0
                ren = render(svg, mask.shape[1], mask.shape[0])
                iou, ch = fidelity(mask, ren)
                n_p, n_s = count_paths_segments(svg)
                rows[m].append((label, iou, ch, n_p, n_s, len(svg.encode()), dt))
    for subset in ("bsds", "cufs"):
        sel = {m: [r for r in rs if r[0].startswith(subset)] for m, rs in rows.items()}
        if not any(sel.values()):
            continue
        n = len(next(iter(sel.values())))
        print(f"\n### {subset}: {n} line maps ({'%.2f MP' % a.megapixels if subset == 'bsds' else 'CUFS sketches, 200x250'})\n")
        print("| tracer | IoU | chamfer px | paths | segments | SVG bytes | time ms | segments ×autotrace | time ×autotrace |")
        print("|---|---|---|---|---|---|---|---|---|")
        base = sel.get("autotrace-centerline")
        bseg = np.mean([r[4] for r in base]) if base else np.nan
        btime = np.mean([r[6] for r in base]) if base else np.nan
        for m, rs in sel.items():
            v = np.array([r[1:] for r in rs], dtype=np.float64)
            mean = v.mean(0)
            print(f"| {m} | {mean[0]:.3f} | {mean[1]:.2f} | {mean[2]:.0f} | {mean[3]:.0f} | {mean[4]:.0f} | "
                  f"{mean[5] * 1e3:.0f} | {mean[3] / bseg:.2f} | {mean[5] / btime:.2f} |")


if __name__ == "__main__":
    main()
