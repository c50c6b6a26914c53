"""The long jobs seen from the page: ``GET /api/jobs/{id}`` a job's state and progress (with
its place in the queue while it waits), ``DELETE /api/jobs/{id}`` cancels it; and what the SVG
and paint routers share: :func:`queue_job` (202 ``{"id", ...}``, 429 when the queue is full),
:func:`finished` (a done job's result, else 404 or 409) and :func:`send` (a result file)."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response

from ._errors import WebError
from ._jobs import Job, QueueFull
from ._state import AppState, State

__all__ = ["router", "queue_job", "job_or_404", "finished", "send"]

router = APIRouter()


def queue_job(state: AppState, kind: str, fn, *args) -> JSONResponse:
    """Queue ``fn(job, *args)``; 202 with the job's state, or 429 when the queue is full."""
    try:
        job = state.jobs.submit(kind, lambda j: fn(j, *args))
    except QueueFull as exc:
        raise WebError(429, str(exc)) from None
    return JSONResponse(job.public(state.jobs.position(job)), status_code=202)


def job_or_404(state: AppState, jid: str) -> Job:
    job = state.jobs.get(jid)
    if job is None:
        raise WebError(404, "unknown or expired job")
    return job


def finished(state: AppState, jid: str, kind: str) -> dict:
    """The result of job ``jid``: 404 when it is unknown or not a ``kind`` job, 409 until it
    is done (or when it failed or was cancelled)."""
    job = job_or_404(state, jid)
    if job.kind != kind:
        raise WebError(404, f"job {jid} is not a {kind} job")
    if job.state != "done":
        raise WebError(409, f"the job is {job.state}" + (f": {job.error}" if job.error else ""))
    return job.result


def send(data: bytes, media: str, filename: str, attach: bool) -> Response:
    headers = {"Cache-Control": "no-store"}
    if attach:
        headers["Content-Disposition"] = f'attachment; filename="{filename}"'
    return Response(data, media_type=media, headers=headers)


@router.get("/api/jobs/{jid}")
async def job_state(jid: str, state: State):
    job = job_or_404(state, jid)
    return job.public(state.jobs.position(job))


@router.delete("/api/jobs/{jid}")
async def job_cancel(jid: str, state: State):
    job = job_or_404(state, jid)
    state.jobs.cancel(job)
    return job.public(state.jobs.position(job))
