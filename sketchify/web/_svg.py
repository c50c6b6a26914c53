"""SVG jobs: ``POST /api/jobs/svg`` ``{"photo", "style", "params", "detail"}`` queues the
tracing of the drawing into pen strokes (202, ``{"id"}``); ``GET /api/jobs/{id}/svg`` writes
the strokes as SVG, ``?paper=a4&pen_mm=0.3`` fitted on a paper size with a pen width in mm (the CLI's pen mode),
``&ink=black`` in black (default: the layers' preview colours), ``&download=1`` as an
attachment. The job takes the tone's strokes too: ``"tone"`` (hatch, stipple, single-line) and
``"hatch_direction"`` (fixed, flow)."""

from __future__ import annotations

import math
import time

from fastapi import APIRouter, Request

import sketchify

from ._checks import json_body, sketch_style
from ._errors import WebError
from ._jobs import Job
from ._jobs_api import finished, queue_job, send
from ._state import State
from ._store import Photo

__all__ = ["router", "DETAIL_LEVELS", "svg_work"]

router = APIRouter()

DETAIL_LEVELS = ("low", "medium", "high")


def svg_work(job: Job, photo: Photo, st, over: dict, options) -> dict:
    """The job: trace ``photo`` drawn in style ``st`` with the tracing ``options``
    (:class:`sketchify.TraceOptions`); the strokes are kept for the SVG."""
    job.report(None, f"tracing the {st.name} drawing")
    img = photo.image
    t0 = time.perf_counter()
    # the style's parameters apart from the tracer's options (both have a min_length)
    strokes, _ink = sketchify.vectorize(img, style=st.name, options=options, params=over)
    job.report(None, "writing SVG")
    h, w = img.shape[:2]
    from vectorize import to_svg

    _text, rep = to_svg(strokes, w, h)
    return {"_strokes": strokes, "width": w, "height": h, "segments": len(strokes),
            "paths": int(rep.get("paths", 0)), "seconds": round(time.perf_counter() - t0, 3)}


def svg_options(paper: str, pen_mm: float | None, ink: str = "preview") -> dict:
    """The keywords of :func:`vectorize.to_svg` for ``?paper=&pen_mm=&ink=`` (checked: 400s),
    from a :class:`sketchify.PaperOptions`: on a paper, the CLI's pen mode (one pen in mm, the
    default 0.3 mm, ``data-pen-width-mm`` on every layer); the page previews the layers in
    their colours unless ``ink=black``."""
    from vectorize import PAPER_SIZES_MM

    if paper != "none" and paper not in PAPER_SIZES_MM:
        raise WebError(400, f"paper must be none or one of {', '.join(PAPER_SIZES_MM)}, got {paper!r}")
    if pen_mm is not None:
        if not (math.isfinite(pen_mm) and 0.05 <= pen_mm <= 10):
            raise WebError(400, f"pen_mm must be a width in [0.05, 10] mm, got {pen_mm!r}")
        if paper == "none":
            raise WebError(400, "a pen width in mm needs a paper size (pick one)")
    try:  # the same paper record, and its checks, as the CLI and the API use
        paper_options = sketchify.PaperOptions(paper=None if paper == "none" else paper, pen_width_mm=pen_mm,
                                               ink=ink)
    except ValueError as exc:
        raise WebError(400, str(exc)) from None
    return paper_options.svg_kwargs()


@router.post("/api/jobs/svg")
async def svg_job(request: Request, state: State):
    body = await json_body(request)
    photo = state.photos.get(body.get("photo"))
    st, over = sketch_style(body)
    detail = body.get("detail", "medium")
    if detail not in DETAIL_LEVELS:
        raise WebError(400, f"detail must be one of {', '.join(DETAIL_LEVELS)}, got {detail!r}")
    try:  # the tone's strokes: the same record and checks as the CLI's --tone / --hatch-direction
        options = sketchify.TraceOptions(detail=detail, tone_as=body.get("tone", "hatch"),
                                         hatch_direction=body.get("hatch_direction", "fixed"))
    except (TypeError, ValueError) as exc:
        raise WebError(400, str(exc)) from None
    return queue_job(state, "svg", svg_work, photo, st, over, options)


@router.get("/api/jobs/{jid}/svg")
async def job_svg(jid: str, state: State, paper: str = "none", pen_mm: float | None = None,
                  ink: str = "preview", download: int = 0):
    from vectorize import to_svg

    res = finished(state, jid, "svg")
    kw = svg_options(paper, pen_mm, ink)
    text, _ = to_svg(res["_strokes"], res["width"], res["height"], **kw)
    return send(text.encode(), "image/svg+xml", "sketch.svg", bool(download))
