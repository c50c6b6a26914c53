"""What every router of the web app shares, as one small object: :class:`AppState` (the
limits, the photo store, the job queue and the preview pool). :func:`create_app` builds it and
keeps it as ``app.state.web``; a route gets it by declaring a parameter of type :data:`State`."""

from __future__ import annotations

import asyncio
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request

from ._errors import WebError, status_of, user_message
from ._jobs import JobQueue
from ._store import PhotoStore

__all__ = ["Limits", "AppState", "State", "app_state"]


@dataclass(frozen=True)
class Limits:
    """What the server accepts (the page shows them).

    max_upload_bytes: largest upload; max_pixels: largest decoded photo (decompression-bomb
    guard, checked from the header before decoding); work_side: photos are kept downscaled
    so that their longer side is at most this (also the largest ``max_side`` of a preview);
    max_photos: photos kept in memory (the least recently used dropped first); paint_*: the
    largest paint job (strokes, steps, canvas side) and the width its results are rendered at.
    """

    max_upload_bytes: int = 25 * 1024 * 1024
    max_pixels: int = 50_000_000
    work_side: int = 2048
    max_photos: int = 16
    paint_strokes: int = 2000
    paint_steps: int = 2000
    paint_size: int = 256
    paint_render_width: int = 2048  # the widest painting the page may ask for (default 768)


@dataclass(frozen=True)
class AppState:
    """The server's state: ``jobs`` runs the long jobs (SVG, painting) on its own threads;
    ``previews`` renders previews and decodes uploads apart from them, so previews stay
    responsive while a painting runs."""

    limits: Limits
    photos: PhotoStore
    jobs: JobQueue
    previews: ThreadPoolExecutor

    @classmethod
    def build(cls, limits: Limits, *, job_workers: int = 1, max_queued: int = 8,
              preview_workers: int | None = None) -> AppState:
        photos = PhotoStore(limits.max_photos)
        jobs = JobQueue(workers=job_workers, max_queued=max_queued)
        previews = ThreadPoolExecutor(max_workers=preview_workers or os.cpu_count() or 2,
                                      thread_name_prefix="sketchify-preview")
        return cls(limits, photos, jobs, previews)

    async def in_previews(self, fn, *args):
        """``fn(*args)`` on the preview pool; its errors become a :class:`WebError`."""
        try:
            return await asyncio.wrap_future(self.previews.submit(fn, *args))
        except WebError:
            raise
        except Exception as exc:
            raise WebError(status_of(exc), user_message(exc)) from exc

    def close(self) -> None:
        """Cancel the jobs and the waiting previews (the app's shutdown)."""
        self.jobs.shutdown()
        self.previews.shutdown(wait=False, cancel_futures=True)


async def app_state(request: Request) -> AppState:
    """The dependency behind :data:`State` (async, so FastAPI does not use a thread for it)."""
    return request.app.state.web


#: a route's parameter ``state: State`` is the app's :class:`AppState`
State = Annotated[AppState, Depends(app_state)]
