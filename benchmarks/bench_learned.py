"""CPU inference time of the Stage B translator at 512x512 and 1 MP, beside the classical styles.

    python benchmarks/bench_learned.py [--model gan/weights/learned.pt] [--threads 2] [--repeats 3]

Times, interleaved in one process on the same photo (scikit-image's astronaut, resized):
the network alone (input maps precomputed), the whole translator (Stage A maps + network),
the ``learned`` style (translator + line thinning), and the classical ``ink`` style and
``cv2.pencilSketch`` for scale. Ratios are to ``cv2.pencilSketch``.
"""

from __future__ import annotations

import argparse
import platform

import cv2
import numpy as np

import sketchify
from evaluation import format_ratios, time_methods
from sketchify.demo import sample_photo


def main() -> None:
    import torch

    from gan import Translator, make_input

    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=None)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    tr = Translator(a.model)
    photo = sample_photo()
    images = {"512x512": cv2.resize(photo, (512, 512), interpolation=cv2.INTER_AREA),
              "1 MP": cv2.resize(photo, (1000, 1000), interpolation=cv2.INTER_CUBIC).clip(0, 1)}
    xs = {k: torch.from_numpy(make_input(v, tr.use_stage_a))[None] for k, v in images.items()}

    def net_only(img):
        key = "512x512" if img.shape[0] == 512 else "1 MP"
        with torch.no_grad():
            tr.net(xs[key])

    methods = {
        "cv2.pencilSketch": lambda im: cv2.pencilSketch((im[..., ::-1] * 255).astype(np.uint8)),
        "network only": net_only,
        "translator (maps + network)": tr,
        "learned style": lambda im: sketchify.sketch(im, style="learned", model=a.model),
        "ink style (FDoG)": lambda im: sketchify.sketch(im, style="ink"),
    }
    res = time_methods(methods, images, repeats=a.repeats)
    print(f"{platform.processor() or platform.machine()}, torch threads {a.threads}, "
          f"params {sum(p.numel() for p in tr.net.parameters()):,}\n")
    print(format_ratios(res, "cv2.pencilSketch"))


if __name__ == "__main__":
    main()
