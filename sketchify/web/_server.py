"""The web app of ``sketchify serve`` (FastAPI on uvicorn), built by :func:`create_app`.

Endpoints (every error is JSON ``{"error": message}`` with a 4xx status; 500 only for a bug),
each in the module of its concern, which holds its ``router``:

- ``_info``: ``GET /`` the page; ``GET /static/...`` its script and style sheet (all local, no
  CDN); ``GET /api/info`` the styles (name, one-line description, parameters with their ranges
  and which are shown as sliders), paint styles, paper sizes, detail levels and the limits.
- ``_photos``: ``POST /api/photo`` the photo as the raw request body (``?name=`` its file
  name, for show): checked (bytes, pixels, decodable), kept in memory downscaled to
  ``work_side`` and answered with ``{"id", "width", "height", ...}``; the bytes are read from a
  private temporary folder that is deleted before the response. ``DELETE /api/photo/{id}``
  forgets it.
- ``_previews``: ``POST /api/sketch`` ``{"photo", "style", "params", "max_side"}`` -> the
  rendered sketch as PNG (a preview with ``max_side``, else the full working size). Runs on the
  preview pool.
- ``_svg``: ``POST /api/jobs/svg`` ``{"photo", "style", "params", "detail"}`` and ``_paint``:
  ``POST /api/jobs/paint`` ``{"photo", "strokes", "style", "steps", "size", "seed"}`` queue a
  long job (202, ``{"id"}``; 429 when the queue is full); ``GET /api/jobs/{id}/svg?paper=a4&
  pen_mm=0.5``, ``/painting.png``, ``/painting.svg`` and ``/process.gif`` its results.
- ``_jobs_api``: ``GET /api/jobs/{id}`` a job's state and progress; ``DELETE /api/jobs/{id}``
  cancels it.

What the routers share is one :class:`~._state.AppState` (the limits, the photo store
``_store``, the job queue ``_jobs`` and the preview pool), kept as ``app.state.web``; the
checks of the request bodies are in ``_checks``, the error messages in ``_errors``.
"""

from __future__ import annotations

from contextlib import asynccontextmanager

try:
    from fastapi import FastAPI
    from fastapi.exceptions import RequestValidationError
    from fastapi.responses import JSONResponse
    from fastapi.staticfiles import StaticFiles
    from starlette.exceptions import HTTPException as StarletteHTTPException
except ImportError as exc:  # pragma: no cover - the extra is missing
    raise ImportError("sketchify serve needs the web extra: pip install 'sketchify[web]'") from exc

import sketchify

from . import _info, _jobs_api, _paint, _photos, _previews, _svg
from ._errors import WebError, status_of, user_message
from ._info import KEY_PARAMS, STATIC
from ._paint import PAINT_STYLES
from ._state import AppState, Limits

# the helpers this module held before the routers were split out, still importable from here
from ._checks import style_overrides  # noqa: F401
from ._info import style_info  # noqa: F401
from ._paint import paint_work  # noqa: F401
from ._photos import UPLOAD_MEMORY_HINT, check_filename, load_upload, upload_limit_hint  # noqa: F401
from ._previews import render_sketch  # noqa: F401
from ._store import Photo, PhotoStore  # noqa: F401
from ._svg import DETAIL_LEVELS, svg_work  # noqa: F401

__all__ = ["create_app", "Limits", "KEY_PARAMS", "PAINT_STYLES"]

#: the routers, in the order their routes are matched
ROUTERS = (_info.router, _photos.router, _previews.router, _svg.router, _paint.router, _jobs_api.router)


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


async def _web_error(request, exc: WebError):
    return _error(exc.status, exc.message)


async def _validation(request, exc: RequestValidationError):
    parts = []
    for e in exc.errors()[:3]:
        loc = ".".join(str(x) for x in e.get("loc", ()) if x != "body")
        parts.append(f"{loc}: {e.get('msg')}" if loc else str(e.get("msg")))
    return _error(422, "bad request: " + "; ".join(parts))


async def _http(request, exc: StarletteHTTPException):
    msg = {404: "not found", 405: "method not allowed"}.get(exc.status_code, str(exc.detail))
    return _error(exc.status_code, msg)


async def _any(request, exc: Exception):
    return _error(status_of(exc), user_message(exc))


ERROR_HANDLERS = {WebError: _web_error, RequestValidationError: _validation,
                  StarletteHTTPException: _http, Exception: _any}


@asynccontextmanager
async def _lifespan(app: FastAPI):
    yield
    app.state.web.close()


def create_app(*, limits: Limits | None = None, job_workers: int = 1, max_queued: int = 8,
               preview_workers: int | None = None) -> FastAPI:
    """The FastAPI app. ``job_workers`` threads run the long jobs (at most ``max_queued``
    waiting or running); ``preview_workers`` threads (default: the CPU count) render previews,
    apart from the jobs, so previews stay responsive while a painting runs."""
    state = AppState.build(limits or Limits(), job_workers=job_workers, max_queued=max_queued,
                           preview_workers=preview_workers)
    app = FastAPI(title="Sketchify", version=sketchify.__version__, lifespan=_lifespan,
                  docs_url="/api/docs", redoc_url=None, openapi_url="/api/openapi.json",
                  exception_handlers=ERROR_HANDLERS)
    app.state.web = state
    # its parts by name too, as before the split (tests reach app.state.jobs)
    app.state.photos, app.state.jobs, app.state.limits = state.photos, state.jobs, state.limits
    for router in ROUTERS:
        app.include_router(router)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
