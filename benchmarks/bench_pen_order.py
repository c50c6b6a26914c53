"""Pen order against vpype: pen-up distance before ordering, after ours (vectorize.order_chains),
after ``vpype linesort`` and after ``vpype linesort --two-opt`` on the same strokes, and the times.

    OMP_NUM_THREADS=1 python benchmarks/bench_pen_order.py            # 3 photos x 4 styles, 500 px
    OMP_NUM_THREADS=1 python benchmarks/bench_pen_order.py --styles ink --photos astronaut

The strokes are those of ``sketchify.vectorize`` (style's default hatching) on the scikit-image
photos resized to a 500 px longer side; they are split into the SVG's plotter layers (outlines,
detail, hatching) and each layer is ordered separately, as ``vectorize.to_svg`` does. vpype sees
each chain as a line from its first to its last point (linesort looks only at the ends). All
distances are vpype's ``pen_up_length`` (between consecutive lines), in
source px, summed over the layers, plus each layer's first move from the origin (0, 0), where a
plotter's pen starts; ``vectorize.order_chains`` starts there too. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _lc(starts, ends, order=None, rev=None):
    import numpy as np
    import vpype as vp

    n = len(starts)
    order = range(n) if order is None else order
    rev = [False] * n if rev is None else rev
    lc = vp.LineCollection()
    for i, r in zip(order, rev):
        a, b = complex(*starts[i]), complex(*ends[i])
        lc.append(np.array([b, a] if r else [a, b]))
    return lc


def _vpype_sort(lc, two_opt):
    import vpype as vp
    from vpype_cli import execute

    doc = vp.Document()
    doc.add(lc, 1)
    t = time.perf_counter()
    out = execute("linesort --two-opt" if two_opt else "linesort", document=doc)
    dt = time.perf_counter() - t
    return _travel(out.layers[1]), out.layers[1].pen_up_length()[0], dt


def _travel(lc) -> float:
    """vpype's pen_up_length plus the first move from the origin (where a plotter's pen starts)."""
    return lc.pen_up_length()[0] + (abs(lc.lines[0][0]) if len(lc) else 0.0)


def measure(strokes, side: int) -> dict:
    import numpy as np

    from vectorize import order_chains
    from vectorize import DETAIL_FRACTION, assign_layers, chain_ends

    lay = assign_layers(strokes, detail_length=DETAIL_FRACTION * side)
    chains = strokes.chains()
    firsts = lay[[c[0] for c in chains]]
    res = dict(chains=len(chains), before=0.0, ours=0.0, greedy=0.0, two_opt=0.0, t_ours=0.0,
               t_greedy=0.0, t_two_opt=0.0, ours_lines=0.0, two_opt_lines=0.0, greedy_lines=0.0)
    for k in sorted(set(int(x) for x in firsts)):
        sub = strokes.subset(np.concatenate([c for c, f in zip(chains, firsts) if f == k]))
        _, st, en = chain_ends(sub)
        if len(st) < 2:
            continue
        res["before"] += _travel(_lc(st, en))
        t = time.perf_counter()
        out, _ = order_chains(sub)
        res["t_ours"] += time.perf_counter() - t
        _, st2, en2 = chain_ends(out)
        res["ours"] += _travel(_lc(st2, en2))
        res["ours_lines"] += _lc(st2, en2).pen_up_length()[0]
        for key, two in (("greedy", False), ("two_opt", True)):
            d, d_lines, dt = _vpype_sort(_lc(st, en), two)
            res[key] += d
            res[key + "_lines"] += d_lines
            res["t_" + key] += dt
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--photos", default="astronaut,chelsea,coffee")
    ap.add_argument("--styles", default="ink,shaded,xdog,pencil")
    ap.add_argument("--side", type=int, default=500)
    a = ap.parse_args(argv)
    import cv2

    cv2.setNumThreads(1)
    import sketchcore
    import sketchify
    from sketchify.demo import sample_photo

    print("| photo | style | chains | before (px) | ours (px) | vpype linesort (px) | vpype linesort --two-opt (px) "
          "| ours / two-opt | ours / two-opt, between lines only | t ours (s) | t linesort (s) | t --two-opt (s) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    tot = {}
    for photo in a.photos.split(","):
        img = sketchcore.resize_max_side(sample_photo(photo), a.side)
        for style in a.styles.split(","):
            strokes, _ = sketchify.vectorize(img, style=style)
            r = measure(strokes, max(img.shape[:2]))
            for k in ("before", "ours", "greedy", "two_opt", "ours_lines", "two_opt_lines"):
                tot.setdefault(style, {}).setdefault(k, 0.0)
                tot[style][k] += r[k]
            print(f"| {photo} | {style} | {r['chains']} | {r['before']:.0f} | {r['ours']:.0f} | {r['greedy']:.0f} | "
                  f"{r['two_opt']:.0f} | {r['ours'] / max(r['two_opt'], 1e-9):.3f} | "
                  f"{r['ours_lines'] / max(r['two_opt_lines'], 1e-9):.3f} | {r['t_ours']:.2f} | "
                  f"{r['t_greedy']:.2f} | {r['t_two_opt']:.2f} |", flush=True)
    for style, t in tot.items():
        print(f"| all | {style} | | {t['before']:.0f} | {t['ours']:.0f} | {t['greedy']:.0f} | {t['two_opt']:.0f} | "
              f"{t['ours'] / max(t['two_opt'], 1e-9):.3f} | {t['ours_lines'] / max(t['two_opt_lines'], 1e-9):.3f} | | | |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
