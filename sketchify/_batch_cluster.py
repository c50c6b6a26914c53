"""The Dask side of a batch (private to :func:`sketchify.batch`): a local cluster sized
against this machine before anything starts (:func:`local_cluster_size`: threads per core,
memory per worker), started with Ctrl-C kept away from its workers (:func:`_sigint_blocked`),
the scheduler settings a batch runs under (:func:`_dask_settings`) and the client a batch
runs on (:func:`_connect`: the caller's, one of a scheduler address, or a new local cluster's).
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

from ._batch_plan import BatchUsageError

__all__ = ["local_cluster_size", "WORKERS_PER_CORE", "MIN_WORKER_MEMORY", "MIN_WORKER_MEMORY_TORCH"]

#: seconds a restarting worker may take, while a batch runs, before its LocalCluster gives it up
_LOST_WORKER_GRACE = 600.0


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


def _dask_settings(retries: int):
    """The Dask settings a batch runs under: ``retries`` worker deaths a task may cause, and
    lost workers waited for.

    A LocalCluster forgets a worker that has not come back ``lost-worker-timeout`` (15 s) after
    it left, and closes its nanny for good; a restart after the time limit (or a killed worker)
    can take longer than that on a loaded machine, and the cluster then runs one worker short."""
    import dask
    from dask.utils import parse_timedelta

    lost = max(parse_timedelta(dask.config.get("distributed.deploy.lost-worker-timeout", "15s")),
               _LOST_WORKER_GRACE)
    return dask.config.set({"distributed.scheduler.allowed-failures": int(retries),
                            "distributed.deploy.lost-worker-timeout": f"{lost}s"})


def _connect(client, scheduler, *, n_workers, memory_limit, threads_per_worker, dashboard, own: dict):
    """The client a batch runs on: ``client`` as given; else a new one of the ``scheduler``
    address; else a new LocalCluster's. What it starts goes into ``own`` (``"client"``,
    ``"cluster"``) as soon as it exists, for the caller to close."""
    from dask.distributed import Client, LocalCluster

    if client is not None:
        return client
    if scheduler is not None:
        own["client"] = Client(scheduler, timeout="20s")
        return own["client"]
    # on this machine only (127.0.0.1), and no fixed port: the scheduler's HTTP server
    # (the dashboard with --dashboard) takes a free one, so two batches never collide
    with _sigint_blocked():
        own["cluster"] = LocalCluster(n_workers=n_workers, threads_per_worker=threads_per_worker,
                                      processes=True, memory_limit=memory_limit, host="127.0.0.1",
                                      dashboard_address="127.0.0.1:0" if dashboard else None,
                                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                                      silence_logs=40)
        own["client"] = Client(own["cluster"])
    return own["client"]
