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
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import signal
import sqlite3
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from sketchcore.errors import SketchifyError
from sketchcore.io import DEFAULT_MAX_PIXELS, IMAGE_EXTENSIONS

#: seconds a restarting worker may take, while a batch runs, before its LocalCluster gives it up
_LOST_WORKER_GRACE = 600.0

__all__ = ["batch", "BatchReport", "plan_outputs", "BATCH_DIR", "KINDS"]

BATCH_DIR = ".sketchify-batch"
KINDS = ("sketch", "svg", "paint")
RASTER_FORMATS = ("png", "jpg", "tif", "webp")
_SCHEMA = """CREATE TABLE IF NOT EXISTS outputs (
    key TEXT PRIMARY KEY, input TEXT NOT NULL, input_sha256 TEXT, params_sha256 TEXT NOT NULL,
    params TEXT NOT NULL, files TEXT NOT NULL, status TEXT NOT NULL, error TEXT,
    attempts INTEGER NOT NULL DEFAULT 0, seconds REAL, updated TEXT NOT NULL)"""


class BatchUsageError(SketchifyError, ValueError):
    """A batch that cannot start (names that collide, no inputs, a bad option)."""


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
             f"{self.total} in {self.seconds:.1f} s ({self.photos_per_second:.2f} photos/s on "
             f"{self.workers} worker(s))")
        if self.retried:
            s += f"; {self.retried} needed a retry"
        return s


# ------------------------------------------------------------------------------------ planning


def _images_under(folder: Path, skip: Path | None = None) -> list[Path]:
    """Image files under ``folder`` (recursively), without those under ``skip`` (the output
    folder, when it lies inside an input folder) or in a manifest folder."""
    skip_r = os.path.realpath(skip) if skip is not None else None
    out = []
    for p in folder.rglob("*"):
        if p.suffix.lower() not in IMAGE_EXTENSIONS or BATCH_DIR in p.parts or not p.is_file():
            continue
        if skip_r is not None and os.path.realpath(p).startswith(skip_r + os.sep):
            continue
        out.append(p)
    return sorted(out)


def _check_not_nested(folder: Path, out: Path) -> None:
    """An input folder that is the output folder, or lies inside it, is refused: the outputs
    would be written among the inputs and read as inputs on the next run (an output folder
    inside an input folder is fine: its files are left out of the inputs)."""
    f, o = os.path.normcase(os.path.realpath(folder)), os.path.normcase(os.path.realpath(out))
    if f == o:
        raise BatchUsageError(f"the output folder {str(out)!r} is the input folder {str(folder)!r}: the outputs "
                              "would land among the photos and be read as inputs on a rerun; give another "
                              "output folder (one inside it, e.g. -o " + os.path.join(str(folder), "sketches")
                              + ", is fine)")
    if f.startswith(o.rstrip(os.sep) + os.sep):
        raise BatchUsageError(f"the input folder {str(folder)!r} lies inside the output folder {str(out)!r}: "
                              "its photos would be taken for outputs; give an output folder outside it")


def plan_outputs(inputs, out, *, kind: str = "sketch", fmt: str = "png") -> list[tuple[Path, str]]:
    """(input file, output path relative to ``out``) for every input image, in order.

    Files give ``<stem>_<ext>.<fmt>`` at the top of ``out``; a folder's images (recursively)
    keep their sub-folders, under the folder's own name when there are several inputs. Raises
    :class:`BatchUsageError` when two inputs would write the same name (case-insensitively) or
    an output would be one of the inputs."""
    inputs = [Path(p) for p in ([inputs] if isinstance(inputs, (str, os.PathLike)) else inputs)]
    if not inputs:
        raise BatchUsageError("no inputs")
    suffix = {"svg": ".svg", "paint": "_paint.png"}.get(kind, f".{fmt}")
    several = len(inputs) > 1
    pairs: list[tuple[Path, str]] = []
    for p in inputs:
        if p.is_dir():
            _check_not_nested(p, Path(out))
            found = _images_under(p, skip=Path(out))
            if not found:
                raise BatchUsageError(f"no images in folder {str(p)!r} (looked for {', '.join(IMAGE_EXTENSIONS)})")
            base = Path(p.resolve().name) if several else Path()
            for f in found:
                rel = f.relative_to(p).parent
                pairs.append((f, str(base / rel / _name(f, suffix))))
        else:
            pairs.append((p, _name(p, suffix)))
    seen: dict[str, Path] = {}
    for f, rel in pairs:
        k = rel.lower()
        if k in seen:
            raise BatchUsageError(f"inputs {str(seen[k])!r} and {str(f)!r} would both write {rel!r} in "
                                  f"{str(out)!r}; rename one or use two runs")
        seen[k] = f
    ins = {os.path.normcase(os.path.realpath(f)) for f, _ in pairs}
    for _, rel in pairs:
        if os.path.normcase(os.path.realpath(Path(out) / rel)) in ins:
            raise BatchUsageError(f"output {str(Path(out) / rel)!r} is one of the inputs; refusing to overwrite it")
    return pairs


def _name(f: Path, suffix: str) -> str:
    ext = f.suffix.lstrip(".")
    return f"{f.stem}_{ext}{suffix}" if ext else f"{f.stem}{suffix}"


def _sha256_file(p: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def _vector_options(options, paper, vector, svg) -> tuple[dict, dict]:
    """(vectorize keywords, save_svg keywords) of the records (or the older dicts)."""
    from ._options import PaperOptions, TraceOptions

    if (options is not None or paper is not None) and (vector or svg):
        raise ValueError("give options= / paper= or the older vector= / svg= dicts, not both")
    if options is None and paper is None:
        return dict(vector or {}), dict(svg or {})
    options = TraceOptions() if options is None else options
    paper = PaperOptions() if paper is None else paper
    if not isinstance(options, TraceOptions) or not isinstance(paper, PaperOptions):
        raise TypeError("options must be a sketchify.TraceOptions and paper a sketchify.PaperOptions")
    return {**options.kwargs(), **paper.hatch_kwargs()}, paper.svg_kwargs()


def _params(kind, style, fmt, overrides, max_side, max_pixels, vector, svg, paint) -> dict:
    """Everything that decides an output's bytes, with the model files' hashes."""
    from . import __version__
    from ._styles import get_style

    p = {"kind": kind, "fmt": fmt, "max_side": max_side, "max_pixels": max_pixels, "version": __version__}
    if kind in ("sketch", "svg"):
        resolved = get_style(style).check(overrides)
        p["style"] = style
        p["overrides"] = dict(sorted(overrides.items()))
        p["style_params"] = {k: (str(v) if isinstance(v, Path) else v) for k, v in sorted(resolved.items())}
        files = {}
        for k, v in resolved.items():
            if v is None and k in _DEFAULT_MODELS:  # the shipped weights: their bytes decide the output
                v = _default_model(k)
            if isinstance(v, (str, Path)) and len(str(v)) < 4096 and Path(v).is_file():
                files[k] = _sha256_file(Path(v))
        if files:
            p["model_sha256"] = files
    if kind == "svg":
        p["vector"], p["svg"] = dict(vector), dict(svg)
    if kind == "paint":
        p["paint"] = dict(paint)
    return json.loads(json.dumps(p, sort_keys=True, default=str))


#: style parameters that name a model file, None meaning the shipped one
_DEFAULT_MODELS = ("model", "edges")


def _default_model(key: str):
    try:
        import gan

        return gan.DEFAULT_MODEL if key == "model" else gan.DEFAULT_EDGES
    except Exception:  # no torch: the style cannot run anyway
        return None


def _params_hash(params: dict) -> str:
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()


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


# ------------------------------------------------------------------------------------ manifest


class Manifest:
    """The batch's record (SQLite, written by the driver alone)."""

    def __init__(self, out: Path):
        (out / BATCH_DIR).mkdir(parents=True, exist_ok=True)
        self.path = out / BATCH_DIR / "manifest.sqlite"
        try:
            self.db = sqlite3.connect(self.path, timeout=30)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            self.db.execute(_SCHEMA)
            self.db.commit()
        except sqlite3.DatabaseError as exc:
            raise BatchUsageError(f"the manifest {str(self.path)!r} cannot be read ({exc}); move it away to "
                                  "start the batch afresh") from None

    def get(self, key: str):
        cur = self.db.execute("SELECT input_sha256, params_sha256, files, status, attempts FROM outputs WHERE key=?",
                              (key,))
        return cur.fetchone()

    def put(self, key, *, input, input_sha256, params, params_sha256, files, status, error=None, attempts=0,
            seconds=None):
        self.db.execute("INSERT OR REPLACE INTO outputs VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                        (key, str(input), input_sha256, params_sha256, json.dumps(params), json.dumps(files),
                         status, error, int(attempts), seconds, time.strftime("%Y-%m-%dT%H:%M:%S")))
        self.db.commit()

    def close(self):
        self.db.close()


def _verdict(row, input_sha, params_sha, out: Path) -> str | None:
    """None when the recorded output can be kept, else why it is redone."""
    if row is None:
        return "new"
    in_sha, p_sha, files, status, _ = row
    if status != "done":
        return "failed before"
    if p_sha != params_sha:
        return "other parameters"
    if in_sha != input_sha:
        return "input changed"
    for rel, sha in json.loads(files).items():
        got = _sha256_file(out / rel)
        if got is None:
            return "output missing"
        if got != sha:
            return "output corrupt"
    return None


def _attempts(out: Path) -> dict:
    counts: dict = {}
    try:
        with open(out / BATCH_DIR / "attempts.jsonl", encoding="utf-8") as f:
            for line in f:
                try:
                    k = json.loads(line)["key"]
                except (ValueError, KeyError):
                    continue
                counts[k] = counts.get(k, 0) + 1
    except OSError:
        pass
    return counts


def _remove_temporaries(out: Path) -> int:
    n = 0
    for p in out.rglob(".sk-*.part"):
        try:
            p.unlink()
            n += 1
        except OSError:
            pass
    return n


# ------------------------------------------------------------------------------------ driver


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        return os.cpu_count() or 1


#: the most worker processes (times their threads) a local cluster may run per core: more only
#: compete for the cores (and each process holds its own copy of the libraries)
WORKERS_PER_CORE = 4
#: the smallest memory limit a local worker can run in. Measured (2-core Linux, Python 3.11): a
#: worker with sketchify loaded holds ~120 MiB idle and ~140 MiB after a 0.16 MP pencil sketch;
#: with torch and the learned network loaded ~460 MiB. Dask pauses a worker at 80% of its limit
#: (and kills it at 95%), so below these floors a batch hangs with every worker paused.
MIN_WORKER_MEMORY = 256 * 2**20
MIN_WORKER_MEMORY_TORCH = 768 * 2**20
_MEMORY_RE = r"(?i)\s*(\d+(\.\d+)?)\s*(b|kb|kib|mb|mib|gb|gib|tb|tib)?\s*"


def _system_memory() -> int:
    try:
        from distributed.system import MEMORY_LIMIT  # the machine's memory, or its cgroup's limit

        return int(MEMORY_LIMIT)
    except Exception:  # pragma: no cover
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def local_cluster_size(workers=None, threads_per_worker=1, memory_limit="auto", *, torch=False,
                       names=("workers", "threads_per_worker", "memory_limit")) -> tuple[int, int]:
    """(worker processes, memory limit per worker in bytes) of a local cluster, checked against
    this machine before anything starts: at most :data:`WORKERS_PER_CORE` threads in all per
    core, and every worker at least :data:`MIN_WORKER_MEMORY` (:data:`MIN_WORKER_MEMORY_TORCH`
    with ``torch``: the learned styles, painting), the workers together no more than the
    machine's memory. ``memory_limit``: ``"auto"`` / None (the machine's memory shared out) or
    a size (``"2GB"``, ``"500MiB"``, a number of bytes). Raises :class:`BatchUsageError` naming
    the option (``names``: how the caller spells workers, threads per worker, memory limit)."""
    from dask.utils import format_bytes, parse_bytes

    import re

    w_name, t_name, m_name = names
    cores = _cores()
    total = _system_memory()
    floor = MIN_WORKER_MEMORY_TORCH if torch else MIN_WORKER_MEMORY
    n = workers or max(1, cores // threads_per_worker)
    if n * threads_per_worker > WORKERS_PER_CORE * cores:
        what = (f"{w_name} {n}" if threads_per_worker == 1
                else f"{w_name} {n} x {t_name} {threads_per_worker}")
        raise BatchUsageError(f"{what}: more threads than this machine's {cores} core(s) can run "
                              f"(at most {WORKERS_PER_CORE} per core, {WORKERS_PER_CORE * cores} here)")
    if memory_limit is None or (isinstance(memory_limit, str) and memory_limit.strip().lower() == "auto"):
        per = total // n
        if per < floor:
            raise BatchUsageError(f"{w_name} {n}: {format_bytes(per)} of memory per worker ({format_bytes(total)} "
                                  f"here), and a worker needs at least {format_bytes(floor)}; use fewer workers")
        return n, per
    if isinstance(memory_limit, str):
        if not re.fullmatch(_MEMORY_RE, memory_limit):
            raise BatchUsageError(f"{m_name} must be 'auto' or a size such as 2GB or 500MiB, got {memory_limit!r}")
        per = int(parse_bytes(memory_limit.replace(" ", "")))
    elif isinstance(memory_limit, (int, float)) and not isinstance(memory_limit, bool) and memory_limit >= 0:
        per = int(memory_limit)
    else:
        raise BatchUsageError(f"{m_name} must be 'auto' or a size such as 2GB or 500MiB, got {memory_limit!r}")
    if per < floor:
        raise BatchUsageError(f"{m_name} {memory_limit}: a worker needs at least {format_bytes(floor)} "
                              f"(it holds ~{format_bytes(floor // 2)} before any photo, and Dask pauses it at 80% "
                              "of its limit); give more, or 'auto'")
    if n * per > total:
        raise BatchUsageError(f"{w_name} {n} x {m_name} {memory_limit} is {format_bytes(n * per)}, more than this "
                              f"machine's {format_bytes(total)}; use fewer workers or a smaller limit")
    return n, per


@contextlib.contextmanager
def _sigint_blocked():
    """SIGINT blocked in this thread while a local cluster starts.

    A terminal's Ctrl-C goes to the whole process group: the worker processes too, where it
    became a KeyboardInterrupt inside Dask's event loop and a traceback on the screen. The
    threads the cluster starts here (its event loop, and from it the threads that spawn every
    worker process, restarts included) inherit this thread's signal mask, and the worker
    processes inherit it through fork and exec, so they never see SIGINT: the driver alone
    gets it and shuts the cluster down. A SIGINT that arrives meanwhile is delivered when
    the block ends (a KeyboardInterrupt there, after the cluster is known and can be closed).

    The multiprocessing resource tracker is started first: starting it from a cluster thread
    would unblock SIGINT in that thread (``resource_tracker.ensure_running`` ends with
    ``SIG_UNBLOCK``, not a restore), and every worker spawned from it would get Ctrl-C again.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    try:
        from multiprocessing import resource_tracker

        resource_tracker.ensure_running()
    except Exception:  # pragma: no cover - without it the workers merely may print on Ctrl-C
        pass
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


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
    try:
        import dask
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise BatchUsageError("batch needs Dask: pip install 'sketchify[batch]'") from None
    from sketchcore.checks import check_in, check_int

    t_start = time.perf_counter()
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
                     "params": params, "threads": threads_per_worker})
    if report.redone:
        say("redoing: " + ", ".join(f"{n} {why}" for why, n in sorted(report.redone.items())))

    own_cluster = None
    try:
        if jobs:
            # a LocalCluster forgets a worker that has not come back ``lost-worker-timeout`` (15 s) after
            # it left, and closes its nanny for good; a restart after the time limit (or a killed worker)
            # can take longer than that on a loaded machine, and the cluster then runs one worker short
            from dask.utils import parse_timedelta

            lost = max(parse_timedelta(dask.config.get("distributed.deploy.lost-worker-timeout", "15s")),
                       _LOST_WORKER_GRACE)
            with dask.config.set({"distributed.scheduler.allowed-failures": int(retries),
                                  "distributed.deploy.lost-worker-timeout": f"{lost}s"}):
                if client is None and scheduler is not None:
                    client = own_client = Client(scheduler, timeout="20s")
                elif client is None:
                    # on this machine only (127.0.0.1), and no fixed port: the scheduler's HTTP server
                    # (the dashboard with --dashboard) takes a free one, so two batches never collide
                    with _sigint_blocked():
                        own_cluster = LocalCluster(n_workers=n_local, threads_per_worker=threads_per_worker,
                                                   processes=True, memory_limit=mem_local, host="127.0.0.1",
                                                   dashboard_address="127.0.0.1:0" if dashboard else None,
                                                   scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                                                   silence_logs=40)
                        client = own_client = Client(own_cluster)
                else:
                    own_client = None
                if dashboard:
                    import importlib.util

                    if importlib.util.find_spec("bokeh") is None:
                        say("note: the Dask dashboard needs bokeh: pip install 'sketchify[batch]'")
                    say(f"Dask dashboard: {client.dashboard_link}")
                _run(client, jobs, manifest, report, params, p_sha, retries, task_timeout, progress, out)
                if own_client is not None:
                    own_client.close()
    finally:
        if own_cluster is not None:
            own_cluster.close()
        manifest.close()
        _remove_temporaries(out)
    after = _attempts(out)
    report.retried = sum(1 for k, v in after.items() if v - before.get(k, 0) > 1)
    report.seconds = time.perf_counter() - t_start
    return report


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

    def record(key, status, error=None, files=None, seconds=None):
        j = by_key[key]
        manifest.put(key, input=j["input"], input_sha256=j["input_sha256"], params=params, params_sha256=p_sha,
                     files=files or {}, status=status, error=error, seconds=seconds)
        if status == "done":
            report.done += 1
            report.task_seconds += seconds or 0.0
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
