"""The outline network's time on ONNX Runtime against its shape: the shipped network beside
other widths and context modules, in one run, before any of them is trained.

    python benchmarks/bench_edge_archs.py --archs 12:8 12:0 16:0 16:2 16:8:1 --mp 1 --threads 1

Each ``WIDTH:DIL[:FROM]`` is a :class:`gan.PiDiNet` (width of the first stage; channels of each
side's context module, 0: none; the first stage with one, ``context_from``, default 0) with
random weights, saved (:func:`gan.save_edges`) and exported
(:func:`gan.export_onnx`) to a temporary folder, then run by :class:`gan.OnnxEdgeDetector` (its
boundary graph) on a random photo of ``--mp`` megapixels, interleaved with the shipped
network, best of ``--repeats`` warm passes. A trained checkpoint (``--checkpoints PATH``) runs
beside them. Time does not depend on the weights; what a shape gives up in quality does, and is
measured by training it (``python -m gan.train_edges``, ``python -m gan.eval_edges``).

On CPUs with AVX-512 ONNX Runtime computes convolutions in blocks of 16 channels, with AVX2
in blocks of 8: a width that is not a multiple of the block costs as much as the next one.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np


def _detector(path):
    import gan

    gan.export_onnx(path)
    return gan.OnnxEdgeDetector(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--archs", nargs="+", default=["12:8", "12:0", "16:0", "16:2", "20:0"], metavar="WIDTH:DIL[:FROM]")
    ap.add_argument("--checkpoints", nargs="*", default=[], help="trained outline checkpoints to time beside them")
    ap.add_argument("--mp", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    import torch

    import gan

    torch.manual_seed(0)
    gan.set_threads(a.threads)
    side = int(round((a.mp * 1e6) ** 0.5))
    photo = np.random.default_rng(0).random((side, side, 3), dtype=np.float32)
    with tempfile.TemporaryDirectory() as tmp:
        nets = {"shipped (gan/weights/edges.pt)": gan.OnnxEdgeDetector()}
        params = {"shipped (gan/weights/edges.pt)": sum(p.numel() for p in gan.load_edges(gan.DEFAULT_EDGES)[0].parameters())}
        for spec in a.archs:
            w, d, *k = (int(v) for v in spec.split(":"))
            k = k[0] if k else 0
            net = gan.PiDiNet(width=w, dil=d, context_from=k).eval()
            path = Path(tmp) / f"w{w}_d{d}_k{k}" / "edges.pt"
            path.parent.mkdir()
            gan.save_edges(path, net)
            name = f"width {w}, dil {d}" + (f", context from stage {k}" if k and d else "")
            nets[name] = _detector(path)
            params[name] = sum(p.numel() for p in net.parameters())
        for c in a.checkpoints:
            nets[c] = gan.OnnxEdgeDetector(c) if gan.onnx_problem(c) is None else _detector(c)
            params[c] = sum(p.numel() for p in gan.load_edges(c)[0].parameters())
        times = {k: [] for k in nets}
        for det in nets.values():  # the first pass of each
            det(photo)
        for _ in range(a.repeats):
            for k, det in nets.items():
                t0 = time.perf_counter()
                det(photo)
                times[k].append(time.perf_counter() - t0)
    base = min(times["shipped (gan/weights/edges.pt)"])
    print(f"\n{side} x {side} px ({side * side / 1e6:.2f} MP), {a.threads} threads, best of {a.repeats}\n")
    print("| network | parameters (all heads) | boundary pass (s) | / shipped |")
    print("|---|---|---|---|")
    rows = []
    for k, ts in times.items():
        rows.append({"network": k, "params": params[k], "s": min(ts), "ratio": min(ts) / base})
        print(f"| {k} | {params[k]:,} | {min(ts):.3f} | {min(ts) / base:.2f}x |")
    if a.json:
        Path(a.json).write_text(json.dumps({"argv": argv, "mp": side * side / 1e6, "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
