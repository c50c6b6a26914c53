"""Time every Stage A filter against cv2.pencilSketch on 0.25, 1 and 4 megapixel photos.

    python benchmarks/bench_filters.py [--repeats 3] [--sizes 0.25 1 4]

All methods run interleaved in one process on the same image (the astronaut photo that
scikit-image ships, resized), so the printed ratios (time / cv2.pencilSketch) are measured
under the same load. Aim: xdog and canny faster than cv2.pencilSketch (ratio < 1); fdog and
pencil no more than 3x slower at 1 MP. Beside them, each method's own floor (the speed issue's
anchors): ``xdog`` against the two Gaussian blurs it is built on (``cv2.GaussianBlur`` at
sigma and k sigma, float32), ``canny`` against OpenCV's ``cv2.Canny`` on the uint8 grey after a
``cv2.GaussianBlur`` at the same sigma (fixed thresholds), and the ``ink`` style against
``cv2.pencilSketch``; these ratios are printed after the table.
"""

from __future__ import annotations

import argparse
import platform

import cv2
import numpy as np

import filters
from evaluation import format_ratios, time_methods
from sketchify.demo import sample_photo


def _pencil_sketch(img):
    bgr = (img[..., ::-1] * 255).astype(np.uint8)
    return cv2.pencilSketch(bgr)


def _two_blurs(img):
    g = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY)
    return cv2.GaussianBlur(g, (0, 0), 0.8), cv2.GaussianBlur(g, (0, 0), 0.8 * 1.6)


def _cv2_canny(img):
    g = (cv2.cvtColor(img, cv2.COLOR_RGB2GRAY) * 255).astype(np.uint8)
    return cv2.Canny(cv2.GaussianBlur(g, (0, 0), 2.0), 20, 50, L2gradient=True)


def _ink(img):
    import sketchify

    return sketchify.sketch(img, style="ink").rendered


#: (method, its anchor) pairs whose ratio is printed after the table
ANCHORS = [("xdog", "two blurs"), ("canny", "cv2.Canny"), ("ink style", "cv2.pencilSketch")]

METHODS = {
    "cv2.pencilSketch": _pencil_sketch,
    "two blurs": _two_blurs,
    "cv2.Canny": _cv2_canny,
    "ink style": _ink,
    "xdog": lambda im: filters.xdog(im),
    "canny": lambda im: filters.canny(im),
    "sobel": lambda im: filters.sobel(im),
    "tone_map": lambda im: filters.tone_map(im),
    "fdog": lambda im: filters.fdog(im),  # default: 2 ETF iterations, as the ink style
    "fdog (3 ETF it.)": lambda im: filters.fdog(im, etf_iterations=3),
    "pencil": lambda im: filters.pencil(im),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", type=float, nargs="+", default=[0.25, 1.0, 4.0])
    a = ap.parse_args()
    base = sample_photo("astronaut")
    images = {}
    for mp in a.sizes:
        side = int(round(np.sqrt(mp * 1e6)))
        images[f"{mp:g} MP"] = cv2.resize(base, (side, side), interpolation=cv2.INTER_CUBIC).clip(0, 1)
    res = time_methods(METHODS, images, repeats=a.repeats)
    print(f"# Stage A filter timings ({platform.processor() or platform.machine()}, "
          f"{cv2.getNumThreads()} OpenCV threads, median of {a.repeats})\n")
    print(format_ratios(res, baseline="cv2.pencilSketch"))
    print("\n| method / its anchor | " + " | ".join(res) + " |\n|---|" + "---|" * len(res))
    for m, anchor in ANCHORS:
        print(f"| {m} / {anchor} | " + " | ".join(f"{res[k][m] / res[k][anchor]:.2f}x" for k in res) + " |")


if __name__ == "__main__":
    main()
