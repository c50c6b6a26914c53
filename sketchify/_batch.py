"""Sketch a whole photo library on Dask distributed: resumable, exactly-once, fault tolerant.

    import sketchify
    report = sketchify.batch(["photos/"], "out/", style="ink", svg=True)           # a LocalCluster
    report = sketchify.batch(["photos/"], "out/", style="learned", client=client)  # your cluster

``sketchify batch INPUTS... -o OUT/`` is the command line (``--scheduler tcp://HOST:PORT`` for an
existing cluster, else a ``LocalCluster`` of ``--workers`` processes). The same code runs both:
the driver plans every output, skips what the manifest says is done and still valid, submits
the rest as Dask tasks (at most as many in flight as the cluster has threads), and records each
result in the manifest as it arrives.

* **Names.** An input's output is a function of the input alone, so that reruns and new inputs
  never move it: ``<folder>/<stem>_<ext>.<fmt>`` (``a.png`` -> ``a_png.png``, ``a.jpg`` ->
  ``a_jpg.png``), folders mirrored recursively; with several inputs each folder goes under its
  own name. Two inputs that would still write one file (case-insensitively) are a usage error
  before any work.
* **Manifest** (``OUT/.sketchify-batch/manifest.sqlite``, written by the driver only): per
  output, the input's path and SHA-256, the job's parameters and their hash, the output files
  and their SHA-256, the status, the error, the attempts and the time. A rerun skips an input
  only when it is ``done`` with the same input hash and parameters and every output file still
  has its recorded hash; otherwise it is redone (missing, corrupt, other parameters, changed
  input, failed before).
* **Faults.** A bad photo fails alone, with its reason. An unexpected exception is retried
  (``retries``); a worker that dies (killed, out of its memory limit) has its task rerun on
  another worker, up to ``retries`` deaths, then the task fails as "worker died". A task over
  ``task_timeout`` seconds fails and its worker is restarted. Outputs are written atomically
  (temporary file + rename); temporaries left by a killed worker are removed at the end.
  Attempts are counted in ``OUT/.sketchify-batch/attempts.jsonl`` (one line per start).

Workers must have sketchify installed and see the inputs and OUT at the same paths (one
machine, or a shared file system).

The code: this module holds :func:`batch` (in named steps), the worker's task
(:func:`run_task`) and the driver's loop (:func:`_run`); :mod:`sketchify._batch_plan` the
names, parameters and manifest; :mod:`sketchify._batch_cluster` the local cluster and the
client.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from sketchcore.errors import SketchifyError
from sketchcore.io import DEFAULT_MAX_PIXELS
from ._options import ESTIMATE_NOTE_SECONDS
from ._batch_cluster import (MIN_WORKER_MEMORY, MIN_WORKER_MEMORY_TORCH, WORKERS_PER_CORE,  # noqa: F401
                             _connect, _dask_settings, local_cluster_size)
from ._batch_plan import (BATCH_DIR, BatchUsageError, Manifest, _attempts, _params, _params_hash,  # noqa: F401
                          _remove_temporaries, _sha256_file, _vector_options, _verdict, plan_outputs)

__all__ = ["batch", "BatchReport", "plan_outputs", "BATCH_DIR", "KINDS"]

KINDS = ("sketch", "svg", "paint")
RASTER_FORMATS = ("png", "jpg", "tif", "webp")


@dataclass
class BatchReport:
    """What a batch did. ``failed``: (input, reason) for every input that has no valid output;
    ``retried``: inputs that needed more than one attempt; ``redone``: reason -> count for inputs
    that the manifest did not accept as done."""

    out: Path
    total: int = 0
    done: int = 0
    skipped: int = 0
    failed: list = field(default_factory=list)
    retried: int = 0
    redone: dict = field(default_factory=dict)
    seconds: float = 0.0
    task_seconds: float = 0.0
    workers: int = 0

    @property
    def photos_per_second(self) -> float:
        return self.done / self.seconds if self.seconds > 0 else 0.0

    def summary(self) -> str:
        s = (f"{self.done} done, {self.skipped} skipped (already done), {len(self.failed)} failed of "
             f"{self.total} in {self.seconds:.1f} s")
        if self.workers:
            s += f" ({self.photos_per_second:.2f} photos/s on {self.workers} worker(s))"
        elif self.total and self.skipped == self.total:
            s += " (nothing to do: every input was already done)"
        if self.retried:
            s += f"; {self.retried} needed a retry"
        return s


# ------------------------------------------------------------------------------------ the task


_WORKER_READY: dict = {}


def _limit_threads(n: int) -> None:
    if _WORKER_READY.get("threads") == n:
        return
    try:
        import cv2

        cv2.setNumThreads(n)
    except Exception:  # pragma: no cover
        pass
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(n)
    from gan import set_threads

    set_threads(n)  # the ONNX Runtime sessions made from now on
    _WORKER_READY["threads"] = n


def _note_attempt(out: Path, key: str) -> None:
    line = json.dumps({"key": key, "pid": os.getpid(), "host": os.uname().nodename, "t": time.time()}) + "\n"
    fd = os.open(out / BATCH_DIR / "attempts.jsonl", os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line.encode())
    finally:
        os.close(fd)


def run_task(job: dict) -> dict:
    """One input on a worker: read it, make its output(s), write them atomically, hash them.

    A bad input is a result (``status: failed`` with the reason), not an exception, so it is not
    retried; anything unexpected raises and Dask retries it."""
    from ._api import sketch
    from sketchcore.io import load_image, save_image

    t0 = time.perf_counter()
    out, key = Path(job["out"]), job["key"]
    _note_attempt(out, key)
    _limit_threads(int(job.get("threads", 1)))
    src, target = Path(job["input"]), out / key
    p = job["params"]
    expected = job.get("input_sha256")
    try:
        if expected is not None and _sha256_file(src) != expected:
            raise SketchifyError(f"{src} changed while the batch ran")
        if p["kind"] == "paint":
            img = load_image(src, max_pixels=p["max_pixels"], max_side=p["max_side"])
        else:  # the decode shrunk to max_side, the style's memory checked from the header
            img = load_image(src, max_pixels=p["max_pixels"], max_side=p["max_side"],
                             stage=p["style"])
        target.parent.mkdir(parents=True, exist_ok=True)
        if p["kind"] == "svg":
            from ._vector import save_svg, vectorize

            strokes, ink = vectorize(img, style=p["style"], max_side=p["max_side"], **p["vector"], params=p["overrides"])
            save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=[src], **p["svg"])
        elif p["kind"] == "sketch":
            res = sketch(img, style=p["style"], max_side=p["max_side"], **p["overrides"])
            save_image(target, res.rendered, protect=[src])
        else:
            from ._paint import paint, save_painting

            q = dict(p["paint"])
            width = q.pop("width")
            pt = paint(img, progress=False, **q)
            save_painting(target, pt, width=width, protect=[src])
    except (SketchifyError, ValueError, TypeError, OSError) as exc:
        return {"key": key, "status": "failed", "error": str(exc) or type(exc).__name__,
                "seconds": time.perf_counter() - t0, "pid": os.getpid()}
    return {"key": key, "status": "done", "files": {key: _sha256_file(target)},
            "seconds": time.perf_counter() - t0, "pid": os.getpid()}


# ------------------------------------------------------------------------------------ driver


def batch(inputs, out, *, style: str | None = None, kind: str = "sketch", fmt: str = "png", overrides: dict | None = None,
          max_side: int | None = None, max_pixels: int = DEFAULT_MAX_PIXELS, options=None, paper=None,
          vector: dict | None = None, svg: dict | None = None, paint: dict | None = None, client=None,
          scheduler: str | None = None,
          workers: int | None = None, threads_per_worker: int = 1, memory_limit: str | None = "auto",
          retries: int = 2, task_timeout: float | None = None, progress: bool = True,
          dashboard: bool = False, log=None) -> BatchReport:
    """Sketch every input image into ``out`` on Dask (see the module's docstring).

    Args:
        inputs: image files and folders (folders recursively).
        out: the output folder (created); its ``.sketchify-batch/`` holds the manifest.
        style, overrides, max_side, max_pixels: as for :func:`sketchify.sketch`.
        options, paper: for ``kind="svg"``, a :class:`sketchify.TraceOptions` and a
            :class:`sketchify.PaperOptions` (the same records as :func:`sketchify.vectorize`
            takes); ``vector`` / ``svg`` are the older keyword-dict form of the same.
        kind: ``"sketch"`` (raster ``fmt``), ``"svg"`` (with ``vector`` = :func:`sketchify.vectorize`
            options and ``svg`` = :func:`sketchify.save_svg` options) or ``"paint"`` (``paint`` =
            :func:`sketchify.paint` options and ``width``).
        client: an existing ``dask.distributed.Client`` (not closed here). Else ``scheduler`` (an
            address) or a new ``LocalCluster`` of ``workers`` processes (default: one per core)
            with ``threads_per_worker`` threads and ``memory_limit`` each.
        retries: how often a task is retried after an unexpected exception, and how many worker
            deaths it may cause before it fails.
        task_timeout: seconds one input may take; over it the task fails and its worker restarts.
        log: a callable for messages (default: stderr when ``progress``).

    Returns:
        a :class:`BatchReport`; inputs that failed are listed in ``report.failed``.
    """
    if style is None:
        from ._styles import default_style

        style = default_style()
    _need_dask()
    t_start = time.perf_counter()
    _check_options(kind=kind, fmt=fmt, retries=retries, threads_per_worker=threads_per_worker, workers=workers,
                   task_timeout=task_timeout, client=client, scheduler=scheduler)
    n_local = mem_local = None
    if client is None and scheduler is None:  # a local cluster: sized against this machine, before any work
        n_local, mem_local = local_cluster_size(workers, threads_per_worker, memory_limit,
                                                torch=kind == "paint" or str(style).startswith("learned"))
    say = log or ((lambda m: print(m, file=sys.stderr)) if progress else (lambda m: None))
    overrides = dict(overrides or {})
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise BatchUsageError(f"{str(out)!r} exists and is not a folder")
    pairs = plan_outputs(inputs, out, kind=kind, fmt=fmt)
    if kind in ("sketch", "svg"):
        from ._styles import get_style

        get_style(style).ready(overrides)  # every parameter checked, the model loaded: before any work
    vector, svg = _vector_options(options, paper, vector, svg)
    params = _params(kind, style, fmt, overrides, max_side, max_pixels, vector, svg, paint or {})
    p_sha = _params_hash(params)
    out.mkdir(parents=True, exist_ok=True)
    manifest = Manifest(out)
    report = BatchReport(out=out, total=len(pairs))
    before = _attempts(out)
    jobs = _pending(pairs, manifest, report, params, p_sha, out, threads=threads_per_worker)
    if report.redone:
        say("redoing: " + ", ".join(f"{n} {why}" for why, n in sorted(report.redone.items())))
    own: dict = {}  # the client and cluster this batch starts (and closes)
    try:
        if jobs:
            with _dask_settings(retries):
                client = _connect(client, scheduler, n_workers=n_local, memory_limit=mem_local,
                                  threads_per_worker=threads_per_worker, dashboard=dashboard, own=own)
                if dashboard:
                    _say_dashboard(client, say)
                _run(client, jobs, manifest, report, params, p_sha, retries, task_timeout, progress, out)
                if own.get("client") is not None:
                    own["client"].close()
    finally:
        if own.get("cluster") is not None:
            own["cluster"].close()
        manifest.close()
        _remove_temporaries(out)
    after = _attempts(out)
    report.retried = sum(1 for k, v in after.items() if v - before.get(k, 0) > 1)
    report.seconds = time.perf_counter() - t_start
    return report


def _need_dask() -> None:
    try:
        import dask  # noqa: F401
        from dask.distributed import Client, LocalCluster  # noqa: F401
    except ImportError:
        raise BatchUsageError("batch needs Dask: pip install 'sketchify[batch]'") from None


def _check_options(*, kind, fmt, retries, threads_per_worker, workers, task_timeout, client, scheduler) -> None:
    """The options of :func:`batch` that need no file, checked before any work."""
    from sketchcore.checks import check_in, check_int

    check_in(kind, "kind", KINDS)
    if kind == "sketch":
        check_in(fmt, "fmt", RASTER_FORMATS)
    check_int(retries, "retries", 0, 100)
    check_int(threads_per_worker, "threads_per_worker", 1, 1024)
    if workers is not None:
        check_int(workers, "workers", 1, 4096)
    if task_timeout is not None and not (0 < float(task_timeout) < float("inf")):
        raise BatchUsageError(f"task_timeout must be a positive number of seconds, got {task_timeout!r}")
    if sum(x is not None for x in (client, scheduler)) > 1:
        raise BatchUsageError("give a client or a scheduler address, not both")


def _pending(pairs, manifest: Manifest, report: BatchReport, params: dict, p_sha: str, out: Path, *,
             threads: int) -> list:
    """The jobs still to run: every (input, output) of ``pairs`` that the manifest does not
    accept as done. A missing or unreadable input fails here, without a task; the skipped, the
    failed and the reasons for redoing go into ``report``."""
    jobs = []
    for f, rel in pairs:
        in_sha = _sha256_file(f) if f.is_file() else None
        why = _verdict(manifest.get(rel), in_sha, p_sha, out)
        if why is None:
            report.skipped += 1
            continue
        if why != "new":
            report.redone[why] = report.redone.get(why, 0) + 1
        if in_sha is None:
            reason = f"{f}: no such file" if not f.exists() else f"{f}: not a readable regular file"
            manifest.put(rel, input=f, input_sha256=None, params=params, params_sha256=p_sha, files={},
                         status="failed", error=reason)
            report.failed.append((f, reason))
            continue
        jobs.append({"key": rel, "input": str(f.resolve()), "input_sha256": in_sha, "out": str(out.resolve()),
                     "params": params, "threads": threads})
    return jobs


def _say_dashboard(client, say) -> None:
    import importlib.util

    if importlib.util.find_spec("bokeh") is None:
        say("note: the Dask dashboard needs bokeh: pip install 'sketchify[batch]'")
    say(f"Dask dashboard: {client.dashboard_link}")

def eta_note(done: int, task_seconds: float, left: int, slots: int) -> str | None:
    """The one-line estimate a batch prints after its first photos: the time left at the pace
    of ``done`` photos that took ``task_seconds`` in all, on ``slots`` worker threads, when
    that is over :data:`ESTIMATE_NOTE_SECONDS` (the same threshold as a paint's estimate)."""
    if done < 1 or left < 1:
        return None
    seconds = task_seconds / done * left / max(1, slots)
    if seconds <= ESTIMATE_NOTE_SECONDS:
        return None
    return (f"note: about {seconds:.0f} s left for {left} photo(s) (at the pace of {done} photo(s) "
            f"on {slots} worker thread(s))")


def _run(client, jobs, manifest, report, params, p_sha, retries, task_timeout, progress, out):
    from dask.distributed import wait
    from tqdm import tqdm

    info = client.scheduler_info()
    report.workers = len(info.get("workers", {}))
    slots = max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))
    by_key = {j["key"]: j for j in jobs}
    todo = list(reversed(jobs))
    running: dict = {}  # future -> submit time
    names: dict = {}  # Dask key -> output key
    bar = tqdm(total=len(jobs), desc="batch", unit="img", disable=not progress, file=sys.stderr)
    first_wave: list = []  # (photos, their task seconds) once the first wave is done

    def record(key, status, error=None, files=None, seconds=None):
        j = by_key[key]
        manifest.put(key, input=j["input"], input_sha256=j["input_sha256"], params=params, params_sha256=p_sha,
                     files=files or {}, status=status, error=error, seconds=seconds)
        if status == "done":
            report.done += 1
            report.task_seconds += seconds or 0.0
            # once, when the second wave of photos is done, at its pace (the first wave's
            # includes each worker's start: imports, the model's load)
            if report.done == slots:
                first_wave.extend([report.done, report.task_seconds])
            elif progress and report.done == 2 * slots:  # done only grows: this comes once
                note = eta_note(report.done - first_wave[0], report.task_seconds - first_wave[1],
                                len(jobs) - report.done - len(report.failed), slots)
                if note:
                    bar.write(note, file=sys.stderr)
        else:
            report.failed.append((Path(j["input"]), error))
        bar.update(1)

    # Ctrl-C sets a flag that the loop turns into KeyboardInterrupt at a safe point: raised at
    # a random bytecode it can land in a Future's __del__, where Python ignores it
    import signal
    import threading

    stop = []
    old_handler = None
    if threading.current_thread() is threading.main_thread():
        old_handler = signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    try:
        while todo or running:
            if stop:
                raise KeyboardInterrupt
            while todo and len(running) < slots:
                j = todo.pop()
                fut = client.submit(run_task, j, key=f"sketchify-{_params_hash(j)[:16]}", retries=int(retries),
                                    pure=False)
                names[fut.key] = j["key"]
                running[fut] = time.monotonic()
            try:
                finished = wait(list(running), timeout=0.5, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                finished = ()
            for fut in finished:
                running.pop(fut)
                key = names.pop(fut.key)
                if fut.status == "finished":
                    r = fut.result()
                    record(key, r["status"], r.get("error"), r.get("files"), r.get("seconds"))
                else:
                    exc = fut.exception()
                    name = type(exc).__name__
                    if name == "KilledWorker":
                        msg = (f"the worker running it died {retries + 1} time(s) (killed, or over its memory "
                               "limit)")
                    else:
                        msg = f"{name}: {exc}"
                    record(key, "failed", msg)
                fut.release()
            if task_timeout is not None:
                now = time.monotonic()
                late = [f for f, t in running.items() if now - t > task_timeout]
                if late:
                    _stop_late(client, late)
                    for fut in late:
                        running.pop(fut)
                        record(names.pop(fut.key), "failed", f"over the time limit of {task_timeout:g} s")
        if stop:
            raise KeyboardInterrupt
    finally:
        if old_handler is not None:
            signal.signal(signal.SIGINT, old_handler)
        bar.close()
        for fut in running:
            fut.cancel()


def _stop_late(client, futures) -> None:
    """Cancel tasks over the time limit and restart the workers running them."""
    keys = {f.key for f in futures}
    try:
        processing = client.processing()
    except Exception:  # pragma: no cover
        processing = {}
    addrs = [w for w, ks in processing.items() if keys & set(ks)]
    for f in futures:
        f.cancel()
    if addrs:
        try:
            client.restart_workers(addrs, timeout=60)
        except Exception:  # pragma: no cover - a worker that cannot restart is gone anyway
            pass
