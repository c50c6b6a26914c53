"""A bounded pool of workers for the long jobs of the web page (SVG tracing, painting).

Jobs wait in a FIFO queue of at most ``max_queued`` entries and run on ``workers`` threads;
each reports its progress (0..1, or None when it cannot tell) and a short message. The
previews of the page never enter this queue, so a long painting does not hold them up.
"""

from __future__ import annotations

import collections
import secrets
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["Job", "JobQueue", "QueueFull", "Cancelled"]


class QueueFull(Exception):
    """The queue already holds ``max_queued`` jobs that have not finished."""


class Cancelled(Exception):
    """Raised inside a job (from :meth:`Job.report`) once the job was cancelled."""


@dataclass
class Job:
    """One long job; its state is read by the page through ``GET /api/jobs/{id}``."""

    kind: str
    id: str = field(default_factory=lambda: secrets.token_urlsafe(12))
    state: str = "queued"  # queued | running | done | error | cancelled
    progress: float | None = 0.0
    message: str = "waiting in the queue"
    error: str | None = None
    result: Any = None
    created: float = field(default_factory=time.monotonic)
    started: float | None = None
    finished: float | None = None
    cancel_requested: bool = False

    def report(self, progress: float | None, message: str | None = None) -> None:
        """Called by the job's work: set progress (clamped to [0, 1]) and message; raises
        :class:`Cancelled` once a cancel was requested, so the work stops at that point."""
        if self.cancel_requested:
            raise Cancelled()
        self.progress = None if progress is None else min(1.0, max(0.0, float(progress)))
        if message is not None:
            self.message = message

    def public(self, position: int | None = None) -> dict:
        now = time.monotonic()
        out = {"id": self.id, "kind": self.kind, "state": self.state, "progress": self.progress,
               "message": self.message, "error": self.error,
               "elapsed_s": round((self.finished or now) - (self.started or now), 3)}
        if position is not None:
            out["queue_position"] = position
        if self.state == "done" and isinstance(self.result, dict):
            out["result"] = {k: v for k, v in self.result.items() if not k.startswith("_")}
        return out


class JobQueue:
    """``workers`` threads, at most ``max_queued`` unfinished jobs, the last ``keep`` finished
    jobs (with their results) kept for the page to fetch."""

    def __init__(self, *, workers: int = 1, max_queued: int = 8, keep: int = 32):
        if workers < 1 or max_queued < 1 or keep < 1:
            raise ValueError("workers, max_queued and keep must be >= 1")
        self.workers, self.max_queued, self.keep = workers, max_queued, keep
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sketchify-job")
        self._jobs: collections.OrderedDict[str, Job] = collections.OrderedDict()
        self._lock = threading.Lock()

    def _unfinished(self) -> list[Job]:
        return [j for j in self._jobs.values() if j.state in ("queued", "running")]

    def submit(self, kind: str, work: Callable[[Job], Any]) -> Job:
        """Queue ``work(job)``; its return value becomes ``job.result``. Raises QueueFull."""
        with self._lock:
            if len(self._unfinished()) >= self.max_queued:
                raise QueueFull(f"the server is busy: {self.max_queued} jobs are already waiting "
                                "or running; try again in a moment")
            job = Job(kind)
            self._jobs[job.id] = job
            self._trim()
        self._pool.submit(self._run, job, work)
        return job

    def _trim(self) -> None:
        done = [j for j in self._jobs.values() if j.state not in ("queued", "running")]
        for j in done[: max(0, len(done) - self.keep)]:
            del self._jobs[j.id]

    def _run(self, job: Job, work: Callable[[Job], Any]) -> None:
        if job.cancel_requested:
            job.state, job.message, job.finished = "cancelled", "cancelled", time.monotonic()
            return
        job.state, job.started, job.message = "running", time.monotonic(), "starting"
        try:
            job.result = work(job)
        except Cancelled:
            job.state, job.message = "cancelled", "cancelled"
        except Exception as exc:  # reported to the page; the worker lives on
            from ._errors import user_message

            job.state, job.error, job.message = "error", user_message(exc), "failed"
        else:
            job.state, job.progress, job.message = "done", 1.0, "done"
        finally:
            job.finished = time.monotonic()

    def get(self, job_id: str) -> Job | None:
        return self._jobs.get(job_id)

    def position(self, job: Job) -> int | None:
        """0-based place among the queued jobs (None when not queued)."""
        if job.state != "queued":
            return None
        with self._lock:
            queued = [j.id for j in self._jobs.values() if j.state == "queued"]
        return queued.index(job.id) if job.id in queued else None

    def cancel(self, job: Job) -> None:
        job.cancel_requested = True
        if job.state == "queued":
            job.message = "cancelling"

    def shutdown(self) -> None:
        for j in list(self._jobs.values()):
            j.cancel_requested = True
        self._pool.shutdown(wait=False, cancel_futures=True)
