"""Byte-for-byte check that a refactor changed no output: hashes of every style's PNG, the SVG
of the vector styles, a trace and a small painting, on the gallery photos.

    python benchmarks/golden_outputs.py --write golden.json     # before the change
    python benchmarks/golden_outputs.py --check golden.json     # after: lists what differs

Runs with one torch/OpenCV thread so the numbers do not depend on the thread count.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")


def outputs(tmp: Path, photos, quick: bool) -> dict:
    import cv2

    cv2.setNumThreads(1)
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        torch = None
    import sketchcore
    import sketchify
    from sketchify.demo import sample_photo

    res = {}

    def digest(p: Path) -> str:
        return hashlib.sha256(p.read_bytes()).hexdigest()

    for name in photos:
        img = sketchcore.resize_max_side(sample_photo(name), 160 if quick else 256)
        for st in sketchify.STYLES:
            if st.startswith("learned") and torch is None:
                continue
            p = tmp / f"{name}_{st}.png"
            sketchify.save_image(p, sketchify.sketch(img, style=st).rendered)
            res[p.name] = digest(p)
        for st in ("ink", "contour") + (("learned",) if torch is not None else ()):
            strokes, ink = sketchify.vectorize(img, style=st, refine_steps=5 if st == "learned" else None)
            p = tmp / f"{name}_{st}.svg"
            sketchify.save_svg(p, strokes, ink.shape[1], ink.shape[0], paper="a4")
            res[p.name] = digest(p)
        rendered = sketchify.sketch(img, style="ink").rendered
        strokes, ink = sketchify.trace(rendered, detail="low")
        p = tmp / f"{name}_trace.svg"
        sketchify.save_svg(p, strokes, ink.shape[1], ink.shape[0])
        res[p.name] = digest(p)
        if torch is not None:
            paint = sketchify.paint(img, strokes=24, size=32, steps=10, seed=0, backend="torch", method="optimize")
            levels = sketchify.paint(img, strokes=200, size=256, finetune_steps=2, seed=0)
            for kind, pt in (("paint", paint), ("paint_levels", levels)):
                for ext in ("png", "svg"):
                    p = tmp / f"{name}_{kind}.{ext}"
                    sketchify.save_painting(p, pt, width=96)
                    res[p.name] = digest(p)
    return res


def main(argv=None) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", help="write the hashes to this JSON file")
    g.add_argument("--check", help="compare with the hashes in this JSON file")
    ap.add_argument("--photos", nargs="+", default=["astronaut", "chelsea", "coffee"])
    ap.add_argument("--quick", action="store_true", help="smaller photos")
    ap.add_argument("--keep", default=None, help="keep the outputs in this folder")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(a.keep or d)
        tmp.mkdir(parents=True, exist_ok=True)
        res = outputs(tmp, a.photos, a.quick)
    if a.write:
        Path(a.write).write_text(json.dumps(res, indent=1, sort_keys=True) + "\n")
        print(f"{len(res)} outputs hashed into {a.write}")
        return 0
    ref = json.loads(Path(a.check).read_text())
    diff = sorted(k for k in set(ref) | set(res) if ref.get(k) != res.get(k))
    for k in diff:
        print(f"DIFFERS: {k}")
    print(f"{len(res) - len([k for k in diff if k in res])} of {len(ref)} outputs identical")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
