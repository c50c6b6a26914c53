"""What ONNX Runtime's first pass over a photo costs against the passes after it: the session's
creation, then three passes of the boundary graph on random photos of ``--mp`` megapixels, each
with its wall time and the minor page faults it took (``getrusage``), in a fresh process per
configuration (a first pass is only first once).

    python benchmarks/bench_first_pass.py --mp 1 --threads 2
    python benchmarks/bench_first_pass.py --mp 1 --edges PATH/edges.pt   # another exported checkpoint
    python benchmarks/bench_first_pass.py --mp 1 --configs default no-arena hugetlb

Configurations: ``default`` (the session options of :class:`gan.OnnxEdgeDetector`: no memory
pattern, the CPU arena on), ``no-arena`` (the CPU arena off) and ``hugetlb`` (the default, with
glibc's transparent huge pages for ``malloc``: ``GLIBC_TUNABLES=glibc.malloc.hugetlb=1``, glibc
2.35 and later on Linux). ``--edges`` reads the checkpoint's exported graphs
(``python -m gan.export_onnx --edges PATH``) through :func:`gan.onnx_manifest`.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

_CHILD = r"""
import json, resource, sys, time
import numpy as np
import onnxruntime as ort

graph, h, w, threads, arena = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == "1"
faults = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_minflt
so = ort.SessionOptions()
so.inter_op_num_threads, so.intra_op_num_threads = 1, threads
so.enable_mem_pattern = False
so.enable_cpu_mem_arena = arena
so.log_severity_level = 3
t, f = time.perf_counter(), faults()
sess = ort.InferenceSession(graph, so, providers=["CPUExecutionProvider"])
out = {"session_s": time.perf_counter() - t, "session_faults": faults() - f, "passes": []}
rng = np.random.default_rng(0)
for _ in range(3):
    x = rng.random((1, 3, h, w), dtype=np.float32)
    t, f = time.perf_counter(), faults()
    sess.run(None, {"x": x})
    out["passes"].append({"s": time.perf_counter() - t, "faults": faults() - f})
out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""

CONFIGS = ("default", "no-arena", "hugetlb")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mp", nargs="+", type=float, default=[1.0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--edges", default=None, help="an outline checkpoint with exported graphs (default: the shipped one)")
    ap.add_argument("--configs", nargs="+", default=["default"], choices=CONFIGS)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    import gan

    man = gan.onnx_manifest(gan.DEFAULT_EDGES if a.edges is None else a.edges)
    graphs = json.loads(man.read_text())["graphs"]
    graph = str(man.with_name(graphs["boundary"]["file"]))
    rows = []
    for mp in a.mp:
        w = max(16, round((mp * 1e6 * 4 / 3) ** 0.5))
        h = max(16, round(w * 3 / 4))
        for cfg in a.configs:
            env = {**os.environ, "OMP_NUM_THREADS": str(a.threads)}
            if cfg == "hugetlb":
                env["GLIBC_TUNABLES"] = "glibc.malloc.hugetlb=1"
            r = subprocess.run([sys.executable, "-c", _CHILD, graph, str(h), str(w), str(a.threads),
                                "0" if cfg == "no-arena" else "1"], env=env, check=True, capture_output=True, text=True)
            row = {"mp": mp, "size": [h, w], "config": cfg, **json.loads(r.stdout)}
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
    print(f"\nthe boundary graph {graph}; {a.threads} threads; one fresh process per row\n")
    print("| MP | config | session (s) | pass 1 (s) | pass 1 faults | pass 2 (s) | pass 2 faults | pass 3 (s) | peak RSS (MiB) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        p = r["passes"]
        print(f"| {r['mp']:g} | {r['config']} | {r['session_s']:.3f} | {p[0]['s']:.3f} | {p[0]['faults']:,} | "
              f"{p[1]['s']:.3f} | {p[1]['faults']:,} | {p[2]['s']:.3f} | {r['peak_rss_mib']:.0f} |")
    if a.json:
        from sketchcore import atomic_write_text

        atomic_write_text(a.json, json.dumps({"argv": sys.argv[1:], "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
