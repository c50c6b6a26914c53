"""Time per photo of every style, raster and SVG, at 0.25 MP and 1 MP, in one process.

    python benchmarks/bench_styles.py --threads 2 --repeats 3 --styles ink learned
    python benchmarks/bench_styles.py --sizes 500 --styles ink learned --variant no-faces:style=learned,faces=off

The photo is scikit-image's astronaut resized to 500x500 (0.25 MP) and 1000x1000 (1 MP); each
time is the best of ``--repeats`` runs after one warm-up (model loading and numba/torch
start-up excluded), interleaved so that the machine's noise hits every style alike. Prints a
Markdown table, the ratio of each style to ``ink`` and to ``cv2.pencilSketch`` (timed the same
way on the same photo: the speed issue's anchor, 323 ms at 1 MP on the day it was filed, so its
1.2 s for the ``learned`` raster and 1 s for the default style's SVG read as 3.7x and 3.1x
``cv2.pencilSketch``).
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import cv2


def best_of(fn, repeats: int) -> float:
    fn()  # warm-up
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--styles", nargs="+", default=["ink", "learned"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[500, 1000], help="square side, px")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--variant", action="append", default=[], metavar="NAME:KEY=VALUE,...",
                    help="a style with overrides as its own row, e.g. 'no-faces:style=learned,faces=off'")
    ap.add_argument("--json", default=None, help="also write the numbers here")
    a = ap.parse_args(argv)
    import sketchify
    from sketchify.demo import sample_photo

    try:
        import torch

        torch.set_num_threads(a.threads)
    except ImportError:  # the core install: the learned styles on ONNX Runtime
        pass
    import gan

    gan.set_threads(a.threads)
    cv2.setNumThreads(a.threads)
    entries = [(st, st, {}) for st in a.styles]
    for v in a.variant:
        name, _, rest = v.partition(":")
        kv = sketchify.parse_overrides([t for t in rest.split(",") if t])
        entries.append((name, kv.pop("style", "learned"), kv))
    rows, anchors = [], {}  # anchors: cv2.pencilSketch's seconds per MP
    for side in a.sizes:
        img = cv2.resize(sample_photo("astronaut"), (side, side), interpolation=cv2.INTER_AREA)
        bgr = cv2.cvtColor((img * 255).astype("uint8"), cv2.COLOR_RGB2BGR)
        anchors[side * side / 1e6] = best_of(lambda: cv2.pencilSketch(bgr), a.repeats)
        for name, st, kv in entries:
            sketchify.get_style(st).ready()
            t_r = best_of(lambda: sketchify.sketch(img, style=st, **kv), a.repeats)
            t_v = best_of(lambda: sketchify.vectorize(img, style=st, params=kv), a.repeats)
            rows.append({"style": name, "mp": side * side / 1e6, "raster_s": t_r, "svg_s": t_v})
            print(json.dumps(rows[-1]), flush=True)
    print(f"\n{platform.processor() or platform.machine()}, {a.threads} threads, best of {a.repeats}\n")
    print("| style | MP | raster (s) | SVG (s) | raster / ink | SVG / ink | raster / pencilSketch | SVG / pencilSketch |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        ink = next(x for x in rows if x["style"] == "ink" and x["mp"] == r["mp"]) if "ink" in a.styles else None
        ps = anchors[r["mp"]]
        ratio = (f"{r['raster_s'] / ink['raster_s']:.2f} | {r['svg_s'] / ink['svg_s']:.2f}") if ink else "- | -"
        print(f"| {r['style']} | {r['mp']:.2f} | {r['raster_s']:.3f} | {r['svg_s']:.3f} | {ratio} "
              f"| {r['raster_s'] / ps:.2f} | {r['svg_s'] / ps:.2f} |")
    for mp, s in anchors.items():
        print(f"cv2.pencilSketch at {mp:.2f} MP: {s:.3f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"threads": a.threads, "repeats": a.repeats, "rows": rows,
                       "pencilSketch_s": {f"{mp:g}": s for mp, s in anchors.items()}}, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
