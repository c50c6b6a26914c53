"""Tracer adapters and SVG measurements shared by the comparison and the tracer benchmark.

Every tracer takes a boolean line map (True = ink) and a scratch folder and returns SVG text;
the registry (:data:`evaluation.TRACERS`, the ``trace`` of a :class:`evaluation.Method`) names
them. potrace comes from Debian (``apt install potrace``), autotrace's centerline mode from PyPI
``pyautotrace``, ``vtracer`` from PyPI; :func:`tracer_status` says which are installed.
"""

from __future__ import annotations

import io
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
from scipy import ndimage as ndi

__all__ = ["tracer_status", "available", "count_paths_segments", "render_svg", "fidelity",
           "run_sketchify", "run_potrace", "run_autotrace", "run_vtracer"]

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


def render_svg(svg: str, w: int, h: int) -> np.ndarray:
    """Re-render with cairosvg (it accepts potrace's pt-sized SVG, which resvg-py 0.5 rejects)."""
    import cairosvg
    from PIL import Image

    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=w, output_height=h,
                           background_color="#ffffff")
    return np.asarray(Image.open(io.BytesIO(bytes(png))).convert("L"), np.float32) / 255.0 < 0.5


def fidelity(mask: np.ndarray, ren: np.ndarray) -> tuple[float, float]:
    """(IoU, symmetric mean chamfer distance in px) of a re-rendered SVG against its line map."""
    inter = float((mask & ren).sum())
    union = float((mask | ren).sum())
    if not ren.any() or not mask.any():
        return (1.0 if union == 0 else 0.0), float("inf") if union else 0.0
    dm = ndi.distance_transform_edt(~mask)
    dr = ndi.distance_transform_edt(~ren)
    return inter / union, float((dm[ren].mean() + dr[mask].mean()) / 2)


def run_sketchify(mask, tmp):
    import sketchify
    import vectorize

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


def tracer_status() -> dict[str, str | None]:
    """name -> None if usable, else why not (a line for the report)."""
    st: dict[str, str | None] = {"sketchify (trace)": None}
    st["potrace"] = None if shutil.which("potrace") else "potrace is not installed (apt install potrace)"
    for name, mod, pkg in (("autotrace-centerline", "autotrace", "pyautotrace"), ("vtracer", "vtracer", "vtracer")):
        try:
            __import__(mod)
            st[name] = None
        except ImportError:
            st[name] = f"{name} is not installed (pip install {pkg})"
    return st


def available() -> dict[str, bool]:
    """name -> whether the tracer is installed here."""
    return {k: v is None for k, v in tracer_status().items()}
