"""Painting precision: any PaintParams settings against each other on the same photos.

    OMP_NUM_THREADS=1 python benchmarks/sweep_paint_precision.py --bsds path/to/BSDS500 --photos 0 7 15 \
        --settings brush=coarse brush=coarse,coarse_fraction=0.5 brush=coarse,relocate_min=0.004

Each setting is ``key=value[,key=value...]`` of :class:`painting.PaintParams` fields (numbers
are parsed, the rest kept as text). Paints BSDS500 val photos (by index in sorted order) at the
PaintParams defaults (300 strokes, 300 steps, 128 px) changed by the setting, settings
interleaved photo by photo (so machine load falls on all of them alike), and prints one JSON
line per setting: L1 per photo, mean, seconds per painting; ``--out`` also writes them as JSON.

``--slic N [N ...]`` adds a reference without strokes: the same photos at the same size cut
into N SLIC superpixels (scikit-image), each filled with its median colour. Its L1 shows how
much detail a few hundred flat regions can hold at all.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def parse_setting(text: str) -> dict:
    out = {}
    for part in filter(None, text.split(",")):
        key, _, val = part.partition("=")
        for typ in (int, float):
            try:
                out[key] = typ(val)
                break
            except ValueError:
                pass
        else:
            out[key] = val
    return out


def slic_l1(image, n: int, size: int) -> float:
    """L1 of the photo (longer side ``size``, as the painter sees it) against its ``n`` SLIC
    superpixels filled with their median colour."""
    import cv2
    from skimage.segmentation import slic

    h0, w0 = image.shape[:2]
    s = size / max(h0, w0)
    img = cv2.resize(np.asarray(image, np.float32), (max(8, round(w0 * s)), max(8, round(h0 * s))),
                     interpolation=cv2.INTER_AREA)
    lab = slic(img, n_segments=n, compactness=10, start_label=0)
    rec = np.zeros_like(img)
    for k in np.unique(lab):
        m = lab == k
        rec[m] = np.median(img[m], 0)
    return float(np.abs(rec - img).mean())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--photos", type=int, nargs="+", default=[0, 7, 15])
    ap.add_argument("--settings", nargs="*", default=["brush=coarse"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--slic", type=int, nargs="*", default=[])
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    import torch

    import painting
    from sketchcore.io import load_image

    torch.set_num_threads(a.threads)
    files = sorted((Path(a.bsds) / "images" / "val").glob("*.jpg"))
    params = [painting.PaintParams().replace(**parse_setting(s)) for s in a.settings]
    rows = []
    for n in a.slic:
        l1 = [round(slic_l1(load_image(files[i]), n, painting.PaintParams().size), 4) for i in a.photos]
        rows.append({"setting": f"slic {n} superpixels, median colour", "photos": [files[i].stem for i in a.photos],
                     "l1": l1, "mean_l1": round(float(np.mean(l1)), 4)})
        print(json.dumps(rows[-1]), flush=True)
    res = {s: {"l1": [], "s": []} for s in a.settings}
    for i in a.photos:
        img = load_image(files[i])
        for s, pp in zip(a.settings, params):
            t = time.perf_counter()
            _, info = painting.paint_optimize(img, pp)
            res[s]["s"].append(round(time.perf_counter() - t, 2))
            res[s]["l1"].append(round(info["l1"], 4))
            print(json.dumps({"photo": files[i].stem, "setting": s, "l1": res[s]["l1"][-1],
                              "s": res[s]["s"][-1]}), flush=True)
    for s in a.settings:
        rows.append({"setting": s, "photos": [files[i].stem for i in a.photos], **res[s],
                     "mean_l1": round(float(np.mean(res[s]["l1"])), 4),
                     "mean_s": round(float(np.mean(res[s]["s"])), 1), "threads": a.threads})
        print(json.dumps(rows[-1]), flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
