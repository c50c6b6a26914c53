"""Inference time of outline-network checkpoints, interleaved in one run.

    python benchmarks/bench_edge_nets.py --models gan/weights/edges.pt checkpoints/edges_v2_dense/last.pt --threads 2

Each checkpoint runs as the styles run it (``gan.EdgeDetector``: folded PDCs, channels-last)
on scikit-image's astronaut resized to 500x500 (0.25 MP) and 1000x1000 (1 MP); median of
``--repeats`` after a warm-up. Ratios are to the first model.
"""

from __future__ import annotations

import argparse
import json

import cv2


def main() -> None:
    import torch

    from evaluation import format_ratios, time_methods
    from gan import EdgeDetector
    from sketchify.demo import sample_photo

    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="+", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    photo = sample_photo()
    images = {"0.25 MP": cv2.resize(photo, (500, 500), interpolation=cv2.INTER_AREA),
              "1 MP": cv2.resize(photo, (1000, 1000), interpolation=cv2.INTER_CUBIC).clip(0, 1)}
    methods = {path: EdgeDetector(path) for path in a.models}
    res = time_methods(methods, images, repeats=a.repeats)
    print(format_ratios(res, next(iter(methods))))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"threads": a.threads, "repeats": a.repeats, "seconds": res}, f, indent=1)


if __name__ == "__main__":
    main()
