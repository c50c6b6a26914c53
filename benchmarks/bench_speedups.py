"""The speed changes of 2026-12-20, each against what it replaced, measured in one run
(docs/results.md, "Speed at the sizes people take").

    python benchmarks/bench_speedups.py --threads 2

* ``etf``: the ``ink`` raster in this (warm) process with the edge tangent flow's compiled
  kernels against its vectorised passes, at ``--sizes`` (square astronaut), interleaved, best of
  ``--repeats``; the two drawings are compared bit for bit;
* ``etf-cold``: whole ``sketchify`` processes (``-s ink --max-side full``) on a 1 MP and a 4 MP
  JPEG with the kernels' fresh-process threshold at 0.5 MP (numba loaded) and out of reach;
* ``tiles``: :func:`gan.predict_heads` at the CLI's default working size (1600 x 1200), whole
  against 1,024 px tiles (the boundary head), interleaved, and their largest difference;
* ``imports``: one fresh process timing numpy + OpenCV, torch, sketchify, the network's load and
  its first pass.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

_IMPORTS = """
import time
t = time.perf_counter(); import numpy, cv2; t1 = time.perf_counter()
import torch; t2 = time.perf_counter()
import sketchify, sketchify.cli; t3 = time.perf_counter()
import gan; det = gan.cached_edge_detector(None); t4 = time.perf_counter()
det.heads(numpy.zeros((64, 64, 3), numpy.float32), want=("boundary",)); t5 = time.perf_counter()
print(f"numpy+cv2 {t1 - t:.2f} s, torch {t2 - t1:.2f} s, sketchify {t3 - t2:.2f} s, "
      f"network load {t4 - t3:.2f} s, first pass {t5 - t4:.2f} s")
"""

_CLI = ("import sys, filters; F = sys.modules[filters.edge_tangent_flow.__module__]; F.JIT_PIXELS = int(sys.argv.pop(1)); "
        "import sketchify.cli as c; sys.exit(c.main(sys.argv[1:]))")


def _best(fn, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return min(ts), out


def etf(sizes, repeats):
    import cv2

    import filters
    import sketchify
    from sketchify.demo import sample_photo

    import numba  # noqa: F401 - loaded: the kernels run at every size
    fdog = sys.modules[filters.edge_tangent_flow.__module__]  # where the flow picks its passes
    kernels = fdog._etf_kernels
    for side in sizes:
        img = cv2.resize(sample_photo("astronaut"), (side, side), interpolation=cv2.INTER_AREA)
        res = {}
        for name, choose in (("vectorised", lambda px: None), ("kernels", kernels)) * 2:
            fdog._etf_kernels = choose
            sketchify.sketch(img, style="ink")
            t, out = _best(lambda: sketchify.sketch(img, style="ink").rendered, repeats)
            res[name] = (min(t, res.get(name, (t,))[0]), out)
        fdog._etf_kernels = kernels
        same = np.array_equal(res["vectorised"][1], res["kernels"][1])
        print(f"etf {side}x{side}: ink raster {res['vectorised'][0]:.3f} s vectorised, {res['kernels'][0]:.3f} s "
              f"kernels ({'identical' if same else 'DIFFERENT'})")


def etf_cold(threads):
    import cv2
    from sketchify.demo import sample_photo

    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    with tempfile.TemporaryDirectory() as tmp:
        for side in (1000, 2000):
            photo = Path(tmp) / f"p{side}.jpg"
            big = cv2.resize(sample_photo("astronaut"), (side, side), interpolation=cv2.INTER_CUBIC)
            cv2.imwrite(str(photo), cv2.cvtColor((big * 255).astype(np.uint8), cv2.COLOR_RGB2BGR))
            for label, px in (("kernels", 500_000), ("vectorised", 10**12)) * 2:
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-c", _CLI, str(px), str(photo), "-o", str(Path(tmp) / "o.png"),
                                "-s", "ink", "-q", "--max-side", "full"], check=True, env=env)
                print(f"etf-cold {side}x{side}: whole process {time.perf_counter() - t0:.2f} s with {label}")


def tiles(repeats):
    import cv2

    from gan import cached_edge_detector, predict_heads
    from sketchify.demo import sample_photo

    img = cv2.resize(sample_photo("astronaut"), (1600, 1200), interpolation=cv2.INTER_CUBIC).clip(0, 1)
    net = cached_edge_detector(None).net
    res = {}
    for name, kw in (("tiled", dict(tile=1024)), ("whole", dict(tile=0))) * 2:
        t, out = _best(lambda: predict_heads(net, img, want=("boundary",), **kw)["boundary"], repeats)
        res[name] = (min(t, res.get(name, (t,))[0]), out)
    diff = float(np.abs(res["tiled"][1] - res["whole"][1]).max())
    print(f"tiles 1600x1200: boundary head {res['tiled'][0]:.2f} s in 1024 px tiles, {res['whole'][0]:.2f} s whole "
          f"(largest difference {diff:.1e})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--parts", nargs="+", default=["etf", "etf-cold", "tiles", "imports"],
                    choices=["etf", "etf-cold", "tiles", "imports"])
    ap.add_argument("--sizes", nargs="+", type=int, default=[500, 1000, 2000], help="square sides for 'etf'")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args(argv)
    import cv2
    import torch

    torch.set_num_threads(a.threads)
    cv2.setNumThreads(a.threads)
    if "etf" in a.parts:
        etf(a.sizes, a.repeats)
    if "etf-cold" in a.parts:
        etf_cold(a.threads)
    if "tiles" in a.parts:
        tiles(a.repeats)
    if "imports" in a.parts:
        subprocess.run([sys.executable, "-c", _IMPORTS], check=True,
                       env={**os.environ, "OMP_NUM_THREADS": str(a.threads)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
