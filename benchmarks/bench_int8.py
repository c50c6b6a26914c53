"""Whether 8-bit integers would speed up the outline network: the shipped boundary graph
quantized by ONNX Runtime's own static quantizer, against the float graph, in one run.

    python benchmarks/bench_int8.py --bsds ../shared/data/bsds500 --calibrate 12 --mp 1 --threads 2

The float graph is the shipped export (``gan/weights/edges.boundary.onnx``, through
:func:`gan.onnx_manifest`). It is pre-processed (``quant_pre_process``) and quantized
(``quantize_static``: per-channel int8 weights, uint8 activations, calibrated on the first
``--calibrate`` BSDS500 train photos) in each format of ``--formats`` (``qdq``: quantize /
dequantize pairs that ONNX Runtime fuses; ``qoperator``: integer operators). Each graph runs
on one BSDS500 val photo resized to ``--mp`` megapixels, best of ``--repeats`` warm passes;
the table gives its time against the float graph's and how far its boundary probabilities
move (largest and mean absolute difference). A faster graph would still need its ODS
measured (``python -m gan.eval_edges``) before it could ship.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def _photo(path: Path) -> np.ndarray:
    import cv2

    return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB).astype(np.float32) / 255


def _input(im: np.ndarray) -> dict:
    return {"x": np.ascontiguousarray(im.transpose(2, 0, 1)[None])}


def _session(path, threads: int):
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    so.enable_mem_pattern = False
    so.log_severity_level = 3
    return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bsds", required=True, help="BSDS500 root (images/train, images/val)")
    ap.add_argument("--calibrate", type=int, default=12, help="train photos that calibrate the activations")
    ap.add_argument("--formats", nargs="+", default=["qdq", "qoperator"], choices=["qdq", "qoperator"])
    ap.add_argument("--mp", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    import cv2
    from onnxruntime.quantization import CalibrationDataReader, QuantFormat, QuantType, quant_pre_process, quantize_static

    import gan

    man = gan.onnx_manifest(gan.DEFAULT_EDGES).resolve()
    fp32 = man.with_name(json.loads(man.read_text())["graphs"]["boundary"]["file"])
    bsds = Path(a.bsds).resolve()
    train = sorted((bsds / "images" / "train").glob("*.jpg"))[: a.calibrate]
    val = sorted((bsds / "images" / "val").glob("*.jpg"))[0]
    if not train:
        raise SystemExit(f"no BSDS500 train photos under {a.bsds}/images/train")

    class Photos(CalibrationDataReader):
        def __init__(self):
            self.left = iter(train)

        def get_next(self):
            p = next(self.left, None)
            return None if p is None else _input(_photo(p))

    im = _photo(val)
    scale = (a.mp * 1e6 / (im.shape[0] * im.shape[1])) ** 0.5
    im = cv2.resize(im, (round(im.shape[1] * scale), round(im.shape[0] * scale)), interpolation=cv2.INTER_LINEAR)
    x = _input(im)
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # the quantizer writes its scratch files (shape inference, calibration) here
        try:
            pre = Path(tmp) / "pre.onnx"
            quant_pre_process(str(fp32), str(pre), skip_symbolic_shape=True)
            graphs = {"float32 (shipped)": fp32}
            for f in a.formats:
                out = Path(tmp) / f"{f}.onnx"
                quantize_static(str(pre), str(out), Photos(), per_channel=True, activation_type=QuantType.QUInt8,
                                weight_type=QuantType.QInt8,
                                quant_format=QuantFormat.QDQ if f == "qdq" else QuantFormat.QOperator)
                graphs[f"int8, {f}"] = out
        finally:
            os.chdir(here)  # before the folder goes
        sessions = {k: _session(p, a.threads) for k, p in graphs.items()}
        prob, times = {}, {k: [] for k in sessions}
        for k, s in sessions.items():  # the first pass of each, and its map
            prob[k] = 1 / (1 + np.exp(-s.run(None, x)[0][0, 0]))
        for _ in range(a.repeats):
            for k, s in sessions.items():
                t0 = time.perf_counter()
                s.run(None, x)
                times[k].append(time.perf_counter() - t0)
    base, ref = min(times["float32 (shipped)"]), prob["float32 (shipped)"]
    print(f"\n{val.name} at {im.shape[1]} x {im.shape[0]} px, {a.threads} threads, best of {a.repeats}, "
          f"calibrated on {len(train)} train photos\n")
    print("| graph | boundary pass (s) | / float32 | largest prob. change | mean prob. change |")
    print("|---|---|---|---|---|")
    rows = []
    for k, ts in times.items():
        d = np.abs(prob[k] - ref)
        rows.append({"graph": k, "s": min(ts), "ratio": min(ts) / base, "max_diff": float(d.max()),
                     "mean_diff": float(d.mean())})
        print(f"| {k} | {min(ts):.3f} | {min(ts) / base:.2f}x | {d.max():.3f} | {d.mean():.4f} |")
    if a.json:
        Path(a.json).write_text(json.dumps({"argv": argv, "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
