"""SVG jobs: ``POST /api/jobs/svg`` ``{"photo", "style", "params", "detail"}`` queues the
tracing of the drawing into pen strokes (202, ``{"id"}``); ``GET /api/jobs/{id}/svg`` writes
the strokes as SVG, ``?paper=a4&pen_mm=0.5`` fitted on a paper size with a pen width in mm,
``&download=1`` as an attachment."""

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

__all__ = ["router", "DETAIL_LEVELS", "pen_width_px", "svg_work"]

router = APIRouter()

DETAIL_LEVELS = ("low", "medium", "high")


def pen_width_px(paper: str, pen_mm: float, width: int, height: int, margin_mm: float = 10.0) -> float:
    """The ``stroke_width`` (source pixels) that draws ``pen_mm`` wide on ``paper`` once the
    drawing is fitted inside the margins as :func:`vectorize.to_svg` fits it."""
    from vectorize import PAPER_SIZES_MM

    pw, ph = PAPER_SIZES_MM[paper]
    if (width > height) != (pw > ph):
        pw, ph = ph, pw
    mm_per_px = min((pw - 2 * margin_mm) / width, (ph - 2 * margin_mm) / height)
    return pen_mm / mm_per_px


def svg_work(job: Job, photo: Photo, st, over: dict, detail: str) -> dict:
    """The job: trace ``photo`` drawn in style ``st``; the strokes are kept for the SVG."""
    job.report(None, f"tracing the {st.name} drawing")
    img = photo.image
    t0 = time.perf_counter()
    # the style's parameters apart from the tracer's options (both have a min_length)
    strokes, _ink = sketchify.vectorize(img, style=st.name, options=sketchify.TraceOptions(detail=detail),
                                        params=over)
    job.report(None, "writing SVG")
    h, w = img.shape[:2]
    from vectorize import to_svg

    _text, rep = to_svg(strokes, w, h)
    return {"_strokes": strokes, "width": w, "height": h, "segments": len(strokes),
            "paths": int(rep.get("paths", 0)), "seconds": round(time.perf_counter() - t0, 3)}


def svg_options(paper: str, pen_mm: float | None, width: int, height: int) -> dict:
    """The keywords of :func:`vectorize.to_svg` for ``?paper=&pen_mm=`` (checked: 400s), from a
    :class:`sketchify.PaperOptions`."""
    from vectorize import PAPER_SIZES_MM

    if paper != "none" and paper not in PAPER_SIZES_MM:
        raise WebError(400, f"paper must be none or one of {', '.join(PAPER_SIZES_MM)}, got {paper!r}")
    stroke_width = None
    if pen_mm is not None:
        if not (math.isfinite(pen_mm) and 0.05 <= pen_mm <= 10):
            raise WebError(400, f"pen_mm must be a width in [0.05, 10] mm, got {pen_mm!r}")
        if paper == "none":
            raise WebError(400, "a pen width in mm needs a paper size (pick one)")
        stroke_width = pen_width_px(paper, pen_mm, width, height)
    # the same paper record as the CLI and the API use
    # the page shows the plotter layers in their preview colours (the CLI writes black)
    return sketchify.PaperOptions(paper=None if paper == "none" else paper, stroke_width=stroke_width,
                                  ink="preview").svg_kwargs()


@router.post("/api/jobs/svg")
async def svg_job(request: Request, state: State):
    body = await json_body(request)
    photo = state.photos.get(body.get("photo"))
    st, over = sketch_style(body)
    detail = body.get("detail", "medium")
    if detail not in DETAIL_LEVELS:
        raise WebError(400, f"detail must be one of {', '.join(DETAIL_LEVELS)}, got {detail!r}")
    return queue_job(state, "svg", svg_work, photo, st, over, detail)


@router.get("/api/jobs/{jid}/svg")
async def job_svg(jid: str, state: State, paper: str = "none", pen_mm: float | None = None,
                  download: int = 0):
    from vectorize import to_svg

    res = finished(state, jid, "svg")
    kw = svg_options(paper, pen_mm, res["width"], res["height"])
    text, _ = to_svg(res["_strokes"], res["width"], res["height"], **kw)
    return send(text.encode(), "image/svg+xml", "sketch.svg", bool(download))
