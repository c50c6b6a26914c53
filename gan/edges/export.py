"""The outline network's ONNX export for :class:`gan.OnnxEdgeDetector` (``python -m gan.export_onnx``).

One graph per set of heads in :data:`gan.edges.runtime.GRAPHS`, traced from the folded
network (every PDC a plain convolution, as the styles run it) with a free height and width,
opset 17; each graph is checked against the PyTorch pass on photos of odd sizes before the
manifest is written (the largest difference of the logits is kept in it).
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np
import torch

from .checkpoint import load_edges
from .runtime import DEFAULT_EDGES, GRAPHS, _sha256, graph_file, onnx_manifest

__all__ = ["export_onnx", "OPSET", "CHECK_TOLERANCE"]

#: the ONNX opset of the export (ONNX Runtime 1.15 and later run it)
OPSET = 17
#: the most the ONNX graphs' logits may differ from PyTorch's at export (float32 sums in
#: another order)
CHECK_TOLERANCE = 1e-3
#: the (height, width) of the check photos: odd sizes, so that every stage's rounding shows
CHECK_SIZES = ((61, 83), (200, 250), (321, 481))


class _Heads(torch.nn.Module):
    def __init__(self, net, heads):
        super().__init__()
        self.net, self.heads = net, tuple(heads)

    def forward(self, x):
        out = self.net.heads(x, want=self.heads)
        return tuple(out[k] for k in self.heads)


def _check_photo(h: int, w: int, seed: int) -> np.ndarray:
    """A photo-like check image: smooth colour fields with edges (not noise, which no network
    was trained on)."""
    import cv2

    rng = np.random.default_rng(seed)
    img = cv2.resize(rng.random((6, 8, 3)).astype(np.float32), (w, h), interpolation=cv2.INTER_CUBIC)
    yy, xx = np.mgrid[:h, :w]
    img[(yy - h / 2) ** 2 + (xx - w / 3) ** 2 < (min(h, w) / 4) ** 2] *= 0.3
    return np.clip(img, 0, 1)


def export_onnx(path=None) -> Path:
    """Export the checkpoint ``path`` (default: the shipped network) as ONNX graphs beside it,
    with a manifest naming the checkpoint's SHA-256 (:func:`gan.onnx_manifest`); returns the
    manifest's path. Raises ValueError when a graph's logits differ from PyTorch's by more
    than :data:`CHECK_TOLERANCE` on the check photos."""
    import onnxruntime as ort

    from sketchcore.io import atomic_write_bytes

    from .predict import _as_input

    pt = DEFAULT_EDGES if path is None else Path(path)
    net, meta = load_edges(pt, fold=True)
    net = net.eval()
    heads = ["boundary"] + [k for k, m in (("lines", net.line_head), ("tone", net.tone_head)) if m is not None]
    where = pt
    graphs, worst = {}, {}
    for g in GRAPHS:
        if not set(g) <= set(heads):
            continue
        dst = graph_file(where, g)
        tmp = dst.with_name(dst.name + ".tmp")
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the tracer's notes on the shape checks it folds
            torch.onnx.export(_Heads(net, g).eval(), (torch.rand(1, 3, 96, 128),), str(tmp), input_names=["x"],
                              output_names=list(g), dynamic_axes={"x": {2: "height", 3: "width"}},
                              dynamo=False, opset_version=OPSET)
        os.replace(tmp, dst)  # atomic: a reader sees the old graph or the new one
        sess = ort.InferenceSession(str(dst), providers=["CPUExecutionProvider"])
        diff = 0.0
        for i, (h, w) in enumerate(CHECK_SIZES):
            im = _check_photo(h, w, i)
            with torch.no_grad():
                ref = net.heads(_as_input(im), want=g)
            got = sess.run(list(g), {"x": np.ascontiguousarray(im.transpose(2, 0, 1)[None])})
            diff = max(diff, *(float(np.abs(o - ref[k].numpy()).max()) for o, k in zip(got, g)))
        if diff > CHECK_TOLERANCE:
            raise ValueError(f"{dst}: the ONNX graph's logits differ from PyTorch's by {diff:.2e} "
                             f"(more than {CHECK_TOLERANCE:g})")
        graphs["+".join(g)] = {"file": dst.name, "sha256": _sha256(dst)}
        worst["+".join(g)] = diff
    manifest = {"source": pt.name, "source_sha256": _sha256(pt), "heads": heads, "stages": int(net.stages),
                "opset": OPSET, "torch": torch.__version__, "onnxruntime": ort.__version__,
                "max_logit_difference": worst, "check_sizes": [list(s) for s in CHECK_SIZES],
                "command": f"python -m gan.export_onnx --edges {pt.name}", "graphs": graphs}
    man = onnx_manifest(where)
    atomic_write_bytes(man, (json.dumps(manifest, indent=1) + "\n").encode())
    return man
