"""What a user waits for: the whole ``sketchify PHOTO -o OUT`` process per style, against the same
style's time inside a warm process, on the same photo, in one run.

    python benchmarks/bench_cold_start.py --styles ink learned --mp 0.25 1 12 --runs 5

For each size a JPEG of scikit-image's astronaut (4:3, ``profile_stages.write_photo``) is
written once. ``cli`` is the median
wall time of ``--runs`` whole processes (``python -m sketchify PHOTO -o OUT.png -s STYLE -q``:
interpreter start, imports, model load, decode, the drawing, the PNG), ``in-process`` the best of
3 calls of ``sketchify.sketch`` on the same file at the CLI's working size in this (warm)
process; ``ratio`` = cli / in-process (the cold-start target: at most 2). ``import`` is the
median time of a process that only imports the CLI and the style's packages (with
``--backends onnx``: ONNX Runtime instead of PyTorch for the ``learned`` styles).

``--batch N`` also times one CLI process that sketches N different photos of each size into a
folder (``python -m sketchify P1 ... PN -o DIR``), against N times the in-process time: what the
start costs once it is shared (``batch / in-process``).

The processes write and read Python's byte code (``__pycache__``), as an installed package's
do: ``PYTHONDONTWRITEBYTECODE`` is removed from their environment (a sandbox may set it, and then
every process compiles the project's sources again), and one untimed CLI process per style and
size writes the byte code first. ``--no-bytecode`` keeps the variable as it is.

``--exit-cost`` also times the end of the process: from the ``atexit`` handlers (the first thing
either ending runs) to the process's end, with the interpreter's teardown
(``sys.exit(sketchify.cli.main())``) and with the ending the ``sketchify`` command has
(:func:`sketchify.cli.run`), median of ``--runs`` processes each.

``--backends onnx torch`` runs each ``learned`` style on each runtime of its outline network
(``SKETCHIFY_BACKEND`` of the processes and of this one, :func:`gan.backend_of`), one after the
other on the same photo.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _wall(cmd, env) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


_ENDING = """
import atexit, sys, time
atexit.register(lambda: open({stamp!r}, "w").write(repr(time.time())))
sys.argv = ["sketchify", *{args!r}]
from sketchify.cli import main, run
run() if {quick} else sys.exit(main())
"""


def _exit_cost(args, env, runs, tmp) -> dict:
    """Median seconds from the atexit handlers to the process's end: ``teardown`` (the
    interpreter's own ending) and ``quick`` (:func:`sketchify.cli.run`'s)."""
    stamp = str(tmp / "stamp.txt")
    out = {}
    for name, quick in (("teardown", False), ("quick", True)):
        ends = []
        for _ in range(runs):
            Path(stamp).unlink(missing_ok=True)  # a run whose handlers did not run fails, not reads the last stamp
            code = _ENDING.format(stamp=stamp, args=list(args), quick=quick)
            subprocess.run([sys.executable, "-c", code], check=True, env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            ends.append(time.time() - float(Path(stamp).read_text()))
        out[name] = statistics.median(ends)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--styles", nargs="+", default=["ink", "learned"])
    ap.add_argument("--mp", nargs="+", type=float, default=[0.25, 1.0, 12.0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2, help="OMP_NUM_THREADS of the processes and of this one")
    ap.add_argument("--backends", nargs="+", default=["auto"], choices=["auto", "onnx", "torch"],
                    help="runtimes of the learned styles' network (SKETCHIFY_BACKEND)")
    ap.add_argument("--batch", type=int, default=0, metavar="N",
                    help="also one process sketching N photos of each size (0: not timed)")
    ap.add_argument("--exit-cost", action="store_true",
                    help="also time the process's end, with and without the interpreter's teardown")
    ap.add_argument("--no-bytecode", action="store_true",
                    help="keep PYTHONDONTWRITEBYTECODE of this environment for the processes")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    env = {**os.environ, "OMP_NUM_THREADS": str(a.threads)}
    if not a.no_bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    import cv2
    import torch
    from profile_stages import write_photo  # the same photos as the stage profile (this script's folder)

    import gan
    import sketchify
    from sketchify.cli_tools import DEFAULT_MAX_SIDE

    torch.set_num_threads(a.threads)
    cv2.setNumThreads(a.threads)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for style, backend in [(s, b) for s in a.styles for b in (a.backends if s.startswith("learned") else ["-"])]:
            os.environ["SKETCHIFY_BACKEND"] = env["SKETCHIFY_BACKEND"] = "auto" if backend == "-" else backend
            mods = "sketchify.cli, sketchify._styles"
            if backend != "-":
                mods += {"torch": ", torch, gan", "onnx": ", onnxruntime, gan"}[gan.backend_of()]
            imp = statistics.median(_wall([sys.executable, "-c", f"import {mods}"], env) for _ in range(a.runs))
            for mp in a.mp:
                photo = write_photo(mp, 0, tmp)
                out = tmp / f"out_{style}_{mp:g}.png"
                cmd = [sys.executable, "-m", "sketchify", str(photo), "-o", str(out), "-s", style, "-q"]
                _wall(cmd, env)  # untimed: writes the byte code of everything this run imports
                cli = [_wall(cmd, env) for _ in range(a.runs)]
                sketchify.sketch(str(photo), style=style, max_side=DEFAULT_MAX_SIDE)  # warm
                inproc = []
                for _ in range(3):
                    t0 = time.perf_counter()
                    sketchify.sketch(str(photo), style=style, max_side=DEFAULT_MAX_SIDE)
                    inproc.append(time.perf_counter() - t0)
                row = dict(style=style, backend=backend, mp=mp, cli_s=statistics.median(cli), cli_runs=cli,
                           import_s=imp, in_process_s=min(inproc))
                row["ratio"] = row["cli_s"] / row["in_process_s"]
                if a.batch > 0:
                    many = [photo]
                    (tmp / "seeds").mkdir(exist_ok=True)
                    for k in range(1, a.batch):  # each its own name: the outputs share one folder
                        many.append(write_photo(mp, k, tmp / "seeds").rename(tmp / f"photo_{mp:g}mp_{k}.jpg"))
                    folder = tmp / f"batch_{style}_{mp:g}"
                    folder.mkdir(exist_ok=True)
                    row["batch_s"] = statistics.median(
                        _wall([sys.executable, "-m", "sketchify", *map(str, many), "-o", str(folder), "-s", style, "-q"],
                              env) for _ in range(a.runs))
                    row["batch_ratio"] = row["batch_s"] / (a.batch * row["in_process_s"])
                if a.exit_cost:
                    row.update({f"exit_{k}_s": v for k, v in
                                _exit_cost([str(photo), "-o", str(out), "-s", style, "-q"], env, a.runs, tmp).items()})
                rows.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
    code = "no byte code written (PYTHONDONTWRITEBYTECODE kept)" if a.no_bytecode else "byte code written first"
    print(f"\n{a.threads} threads; median of {a.runs} processes ({code}); in-process: best of 3 warm calls\n")
    extra = f" one process, {a.batch} photos (s) | batch / in-process |" if a.batch > 0 else ""
    extra += " end with teardown (s) | quick end (s) |" if a.exit_cost else ""
    print("| style | network on | MP | whole CLI process (s) | imports (s) | in-process (s) | CLI / in-process |" + extra)
    print("|---|---|---|---|---|---|---|" + ("---|---|" if a.batch > 0 else "") + ("---|---|" if a.exit_cost else ""))
    for r in rows:
        more = f" {r['batch_s']:.2f} | {r['batch_ratio']:.1f} |" if a.batch > 0 else ""
        more += f" {r['exit_teardown_s']:.3f} | {r['exit_quick_s']:.3f} |" if a.exit_cost else ""
        print(f"| {r['style']} | {r['backend']} | {r['mp']:g} | {r['cli_s']:.2f} | {r['import_s']:.2f} | {r['in_process_s']:.2f} "
              f"| {r['ratio']:.1f} |" + more)
    if a.json:
        from sketchcore import atomic_write_text

        atomic_write_text(a.json, json.dumps({"argv": sys.argv[1:], "rows": rows}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
