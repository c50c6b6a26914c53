"""The centreline tracer's time on the ink of each style, line drawings and a dense raster.

    python benchmarks/bench_trace_speed.py --styles learned ink pencil --side 1000

Each style draws scikit-image's astronaut at ``--side`` px square (:func:`sketchify.sketch`);
:func:`vectorize.trace_paths` then traces that raster ink, best of ``--repeats`` after one
warm-up (numba's load excluded). ``pencil``'s raster carries its tone, a dense ink that
skeletonizes into junctions of thousands of ends: what ``sketchify trace`` meets on a shaded
drawing. (The SVG of a style traces its lines only; ``benchmarks/profile_stages.py`` times
that.) Run the same command at an older commit (``PYTHONPATH=that checkout``) to compare.
"""

from __future__ import annotations

import argparse
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--styles", nargs="+", default=["learned", "ink", "pencil"])
    ap.add_argument("--side", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args(argv)
    import cv2

    import sketchify
    from sketchify.demo import sample_photo
    from vectorize import trace_paths

    img = cv2.resize(sample_photo("astronaut"), (a.side, a.side), interpolation=cv2.INTER_AREA)
    print(f"| style's raster ink, {a.side} px | ink pixels | traced paths | trace (s) |\n|---|---|---|---|")
    for style in a.styles:
        ink = sketchify.sketch(img, style=style).ink
        paths = trace_paths(ink)  # warm-up
        ts = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            trace_paths(ink)
            ts.append(time.perf_counter() - t0)
        print(f"| {style} | {float((ink > 0.5).mean()):.1%} | {len(paths)} | {min(ts):.3f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
