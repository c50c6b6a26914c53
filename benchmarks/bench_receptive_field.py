"""How far one pixel reaches in an outline network: the tile margin it needs.

    python benchmarks/bench_receptive_field.py --edges gan/weights/edges.pt PATH/edges.pt

Each checkpoint runs (PyTorch, folded) on scikit-image's astronaut at ``--side`` px and on the same
photo with its centre pixel changed; per head, the farthest pixel (Chebyshev distance from the
changed one, px) whose logit moved by more than ``--tol``. A tile whose margin is at least
that distance gives the whole photo's logits at its centre to ``--tol``
(:data:`gan.edges.heads.TILE_MARGIN`; ``tests/gan/test_tiled_inference.py`` checks the tiles).
"""

from __future__ import annotations

import argparse

import numpy as np


def reach(net, photo: np.ndarray, tol: float) -> dict:
    import torch

    h, w = photo.shape[:2]
    changed = photo.copy()
    changed[h // 2, w // 2] = 1.0 - changed[h // 2, w // 2]
    with torch.no_grad():
        a, b = (net.heads(torch.from_numpy(np.ascontiguousarray(p.transpose(2, 0, 1)))[None])
                for p in (photo, changed))
    yy, xx = np.mgrid[0:h, 0:w]
    dist = np.maximum(np.abs(yy - h // 2), np.abs(xx - w // 2))
    out = {}
    for k in a:
        moved = np.abs((a[k] - b[k])[0, 0].numpy()) > tol
        out[k] = int(dist[moved].max()) if moved.any() else 0
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--edges", nargs="+", default=["gan/weights/edges.pt"])
    ap.add_argument("--side", type=int, default=640)
    ap.add_argument("--tol", type=float, default=1e-4)
    a = ap.parse_args(argv)
    import cv2
    import torch

    import gan
    from sketchify.demo import sample_photo

    torch.set_num_threads(1)
    photo = cv2.resize(sample_photo("astronaut"), (a.side, a.side), interpolation=cv2.INTER_AREA).astype(np.float32)
    print(f"| checkpoint | head | reach (px, logits moved by > {a.tol:g}) |\n|---|---|---|")
    for path in a.edges:
        net, _ = gan.load_edges(path)
        for k, v in reach(net.eval(), photo, a.tol).items():
            print(f"| {path} | {k} | {v} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
