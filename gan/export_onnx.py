"""``python -m gan.export_onnx [--edges PATH]``: the outline network's ONNX graphs and manifest
beside its checkpoint (:func:`gan.export_onnx`), so that the ``learned`` styles run on ONNX Runtime
(no PyTorch at run time). Needs torch and onnxruntime."""

from __future__ import annotations

import argparse


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m gan.export_onnx", description=__doc__)
    ap.add_argument("--edges", default=None, help="the outline checkpoint (default: the shipped gan/weights/edges.pt)")
    a = ap.parse_args(argv)
    import json

    from gan.edges.export import export_onnx

    man = export_onnx(a.edges)
    meta = json.loads(man.read_text())
    for k, g in meta["graphs"].items():
        print(f"{man.with_name(g['file'])}: heads {k}, logits within {meta['max_logit_difference'][k]:.1e} of PyTorch")
    print(f"wrote {man}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
