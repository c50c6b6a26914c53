"""sketchify batch (Dask) against the plain serial command: throughput, overhead, a fault run
and a resume run.

    python benchmarks/bench_batch.py --bsds path/to/BSDS500 --work /tmp/bench_batch [--n 200]

1. Photos: the first N BSDS500 train photos resized to 0.25 MP (612x408 / 408x612), written
   once under WORK/photos.
2. Throughput for ``ink`` and ``learned``: ``sketchify WORK/photos -o OUT`` (serial, one
   process) and ``sketchify batch WORK/photos -o OUT --workers W`` for W = 1, 2, each in a new
   process with a fresh OUT, wall-clock from start to exit; the overhead per task is
   (batch wall - the tasks' own seconds summed / W) / N.
3. Fault run (``ink``, 2 workers): one worker process killed with SIGKILL when half the photos
   are done; the job's exit status, how many tasks ran more than once, and every output checked
   against the manifest (exists once, hash matches).
4. Resume run (``ink``, 2 workers): SIGINT to the command at ~50%, then the same command again;
   photos redone = attempts of the second run.

Prints Markdown tables and writes WORK/bench_batch.json.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def photos(bsds: Path, work: Path, n: int) -> Path:
    import cv2

    out = work / "photos"
    out.mkdir(parents=True, exist_ok=True)
    src = sorted((bsds / "images" / "train").glob("*.jpg"))[:n]
    for p in src:
        q = out / f"{p.stem}.jpg"
        if not q.exists():
            img = cv2.imread(str(p))
            h, w = img.shape[:2]
            size = (612, 408) if w >= h else (408, 612)
            cv2.imwrite(str(q), cv2.resize(img, size, interpolation=cv2.INTER_CUBIC), [cv2.IMWRITE_JPEG_QUALITY, 95])
    return out


def _run(args, env=None) -> tuple[float, subprocess.CompletedProcess]:
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "sketchify", *map(str, args)], capture_output=True, text=True,
                       cwd=ROOT, env=env)
    return time.perf_counter() - t, r


def _manifest(out: Path):
    db = sqlite3.connect(out / ".sketchify-batch" / "manifest.sqlite")
    try:
        return db.execute("SELECT key, status, files, seconds FROM outputs").fetchall()
    finally:
        db.close()


def _attempt_lines(out: Path) -> list[dict]:
    p = out / ".sketchify-batch" / "attempts.jsonl"
    return [json.loads(x) for x in p.read_text().splitlines()] if p.exists() else []


def _check(out: Path, n: int) -> dict:
    import hashlib

    rows = _manifest(out)
    ok = 0
    for key, st, files, _ in rows:
        if st != "done":
            continue
        for rel, sha in json.loads(files).items():
            p = out / rel
            if p.is_file() and hashlib.sha256(p.read_bytes()).hexdigest() == sha:
                ok += 1
    outputs = [p for p in out.rglob("*") if p.is_file() and ".sketchify-batch" not in p.parts]
    return {"rows": len(rows), "valid": ok, "files": len(outputs), "temporaries": len(list(out.rglob(".sk-*.part"))),
            "expected": n}


def _wait_count(out: Path, k: int, proc, timeout=900) -> None:
    t = time.time()
    while time.time() - t < timeout and proc.poll() is None:
        if len([p for p in out.glob("*.png")]) >= k:
            return
        time.sleep(0.05)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bsds", required=True)
    ap.add_argument("--work", default="/tmp/bench_batch")
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--styles", nargs="+", default=["ink", "learned"])
    ap.add_argument("--skip", nargs="*", default=[], choices=["throughput", "fault", "resume"])
    a = ap.parse_args(argv)
    work = Path(a.work)
    src = photos(Path(a.bsds), work, a.n)
    n = len(list(src.glob("*.jpg")))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    res: dict = {"n": n, "throughput": [], "cores": len(os.sched_getaffinity(0))}

    import shutil

    if "throughput" not in a.skip:
        print("| style | run | photos | wall (s) | photos/s | x serial | overhead per task (ms) |")
        print("|---|---|---:|---:|---:|---:|---:|")
        for style in a.styles:
            serial = None
            for mode, extra in (("serial", None), ("batch, 1 worker", 1), ("batch, 2 workers", 2)):
                out = work / f"out_{style}_{mode.replace(' ', '').replace(',', '_')}"
                shutil.rmtree(out, ignore_errors=True)
                if extra is None:
                    wall, r = _run([src, "-o", out, "-s", style, "-q"], env)
                    over = ""
                else:
                    wall, r = _run(["batch", src, "-o", out, "-s", style, "--workers", extra, "-q"], env)
                    task_s = sum(row[3] or 0.0 for row in _manifest(out))
                    over = f"{1000 * (wall - task_s / extra) / n:.0f}"
                assert r.returncode == 0, r.stderr[-2000:]
                serial = wall if extra is None else serial
                row = {"style": style, "mode": mode, "wall_s": wall, "photos_per_s": n / wall,
                       "x_serial": serial / wall, "overhead_ms": over}
                res["throughput"].append(row)
                print(f"| {style} | {mode} | {n} | {wall:.1f} | {n / wall:.2f} | {serial / wall:.2f} | {over} |",
                      flush=True)

    if "fault" not in a.skip:
        out = work / "out_fault"
        shutil.rmtree(out, ignore_errors=True)
        t = time.perf_counter()
        p = subprocess.Popen([sys.executable, "-m", "sketchify", "batch", str(src), "-o", str(out), "-s", "ink",
                              "--workers", "2", "-q"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        _wait_count(out, n // 2, p)
        lines = _attempt_lines(out)
        running = {x["pid"] for x in lines[-2:]}
        victim = max(running)
        os.kill(victim, signal.SIGKILL)
        _, err = p.communicate(timeout=1800)
        wall = time.perf_counter() - t
        lines = _attempt_lines(out)
        counts: dict = {}
        for x in lines:
            counts[x["key"]] = counts.get(x["key"], 0) + 1
        chk = _check(out, n)
        res["fault"] = {"returncode": p.returncode, "killed_pid": victim, "wall_s": wall,
                        "tasks_run_more_than_once": sum(v > 1 for v in counts.values()), "attempts": len(lines), **chk}
        print(f"\nfault run: exit {p.returncode}, killed worker pid {victim} at {n // 2} outputs, "
              f"{res['fault']['tasks_run_more_than_once']} task(s) ran more than once, {len(lines)} attempts for {n} "
              f"photos, {chk['valid']}/{n} outputs valid against the manifest, {chk['files']} output files, "
              f"{chk['temporaries']} temporaries left, {wall:.1f} s", flush=True)

    if "resume" not in a.skip:
        out = work / "out_resume"
        shutil.rmtree(out, ignore_errors=True)
        args = ["batch", str(src), "-o", str(out), "-s", "ink", "--workers", "2", "-q"]
        p = subprocess.Popen([sys.executable, "-m", "sketchify", *args], cwd=ROOT, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait_count(out, n // 2, p)
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=300)
        before_rows = len(_manifest(out))
        before_files = len(list(out.glob("*.png")))
        before_attempts = len(_attempt_lines(out))
        wall, r = _run(args, env)
        redone = len(_attempt_lines(out)) - before_attempts
        chk = _check(out, n)
        res["resume"] = {"interrupt_returncode": p.returncode, "recorded_before": before_rows,
                         "files_before": before_files, "redone": redone, "rerun_returncode": r.returncode,
                         "rerun_wall_s": wall, **chk}
        print(f"\nresume run: interrupted (exit {p.returncode}) with {before_rows} photos recorded and {before_files} "
              f"files written; the rerun (exit {r.returncode}, {wall:.1f} s) redid {redone} photo(s) "
              f"(missing: {n - before_rows}); {chk['valid']}/{n} outputs valid, {chk['files']} files", flush=True)
    (work / "bench_batch.json").write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
