"""Paint jobs: ``POST /api/jobs/paint`` ``{"photo", "strokes", "style", "steps", "size",
"seed"}`` queues a painting by :mod:`painting`'s optimiser (202, ``{"id"}``; 501 without
PyTorch), its progress reported step by step; ``GET /api/jobs/{id}/painting.png``,
``/painting.svg`` and ``/process.gif`` (the painting stroke by stroke) are its results."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
from fastapi import APIRouter, Request

import sketchify

from .._paint import PAINT_METHODS, levels_finetune
from ._checks import int_field, json_body
from ._errors import WebError
from ._jobs import Job
from ._jobs_api import finished, queue_job, send
from ._state import Limits, State
from ._store import Photo

__all__ = ["router", "PAINT_STYLES", "paint_options", "paint_work"]

router = APIRouter()

#: the brush styles of :func:`sketchify.paint`, with a line each for the page
PAINT_STYLES = {
    "medium": "medium abstraction (the default)",
    "smooth": "little abstraction: close to the photo",
    "coarse": "strong abstraction: large, loose strokes",
    "short": "strokes kept short",
    "thin": "strokes kept thin",
    "short-thin": "short and thin strokes",
    "noisy": "jittered strokes, a hand-made look",
}


#: the paint textures the page offers (raster output; the SVG keeps flat strokes)
PAINT_TEXTURES = ("none", "oil", "impasto", "knife")


def paint_options(body: dict, limits: Limits) -> dict:
    """The keywords of :func:`paint_work` from a request body, each checked (400s)."""
    style = body.get("style", "medium")
    if style not in PAINT_STYLES:
        raise WebError(400, f"style must be one of {', '.join(PAINT_STYLES)}, got {style!r}")
    texture = body.get("texture", "none")
    if texture not in PAINT_TEXTURES:
        raise WebError(400, f"texture must be one of {', '.join(PAINT_TEXTURES)}, got {texture!r}")
    painter = body.get("painter", False)
    if not isinstance(painter, bool):
        raise WebError(400, f"painter must be true or false, got {painter!r}")
    method = body.get("method", "network" if painter else "levels")
    if method not in PAINT_METHODS:
        raise WebError(400, f"method must be one of {', '.join(PAINT_METHODS)}, got {method!r}")
    size = int_field(body, "size", min(128, limits.paint_size), 16, limits.paint_size)
    usual = levels_finetune(size) if method == "levels" else 100 if method == "network" else 300
    return dict(strokes=int_field(body, "strokes", min(300, limits.paint_strokes), 1, limits.paint_strokes),
                steps=int_field(body, "steps", min(usual, limits.paint_steps), 0, limits.paint_steps), size=size,
                seed=int_field(body, "seed", 0, 0, 2**31 - 1), style=style,
                width=int_field(body, "width", min(768, limits.paint_render_width), 64, limits.paint_render_width),
                texture=texture, method=method)


def _paint_with_progress(job: Job, img: np.ndarray, *, strokes, style, steps, size, seed):
    """Paint through the painting package's public optimiser, reporting progress every step."""
    from painting import PaintParams, paint_optimize

    def cb(step, *_):
        job.report(0.9 * (step + 1) / max(1, steps), f"step {step + 1} of {steps}")

    t0 = time.perf_counter()
    s, info = paint_optimize(img, PaintParams(strokes=strokes, brush=style, steps=steps, size=size, seed=seed),
                             callback=cb)
    info["seconds"] = time.perf_counter() - t0
    info.pop("params", None)
    return sketchify.Painting(s, info)


def paint_work(job: Job, photo: Photo, opts: dict) -> dict:
    """The job: paint ``photo`` (from the grid, or from the shipped painter network's strokes
    with ``painter``), drawn ``width`` px wide with its ``texture``; the PNG, SVG and GIF are
    kept for the page to fetch."""
    job.report(0.0, "starting")
    opts = dict(opts)
    width, texture, method = opts.pop("width"), opts.pop("texture"), opts.pop("method")
    img = photo.at(max(256, opts["size"] * 2))
    if method == "levels":  # coarse to fine, the steps per level (no per-step progress)
        job.report(0.05, "the painter network, coarse to fine, each level fine-tuned")
        painting = sketchify.paint(img, strokes=opts["strokes"], size=opts["size"], seed=opts["seed"],
                                   finetune_steps=opts["steps"], method="levels")
    elif method == "network":  # the network's strokes, then the steps as a fine-tune
        job.report(0.05, "the painter network's strokes, then the fine-tune")
        painting = sketchify.paint(img, strokes=opts["strokes"], brush=opts["style"], size=opts["size"],
                                   seed=opts["seed"], painter="default", finetune_steps=opts["steps"])
    else:
        painting = _paint_with_progress(job, img, **opts)
    job.report(0.92, "rendering the painting and its process, stroke by stroke")
    tmp = tempfile.mkdtemp(prefix="sketchify-web-")
    try:
        png, gif, svg = (os.path.join(tmp, n) for n in ("p.png", "p.gif", "p.svg"))
        every = max(1, opts["strokes"] // 30)  # about 30 frames
        sketchify.save_painting(png, painting, width=width, animation=gif, frames_every=every,
                                texture=None if texture == "none" else texture)
        sketchify.save_painting(svg, painting, width=width)
        out = {n: Path(p).read_bytes() for n, p in (("_png", png), ("_gif", gif), ("_svg", svg))}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    l1 = painting.info.get("final_l1", painting.info.get("l1"))
    out.update(strokes=len(painting.strokes), steps=opts["steps"], width=width, texture=texture, method=method,
               seconds=round(float(painting.info.get("seconds", 0.0)), 2))
    if isinstance(l1, (int, float)) and math.isfinite(l1):
        out["l1"] = round(float(l1), 4)
    return out


@router.post("/api/jobs/paint")
async def paint_job(request: Request, state: State):
    body = await json_body(request)
    photo = state.photos.get(body.get("photo"))
    opts = paint_options(body, state.limits)
    try:
        import torch  # noqa: F401
    except ImportError:
        raise WebError(501, "painting needs PyTorch, which this server does not have: "
                            "pip install 'sketchify[torch]'") from None
    return queue_job(state, "paint", paint_work, photo, opts)


@router.get("/api/jobs/{jid}/painting.png")
async def job_png(jid: str, state: State):
    return send(finished(state, jid, "paint")["_png"], "image/png", "painting.png", False)


@router.get("/api/jobs/{jid}/painting.svg")
async def job_paint_svg(jid: str, state: State):
    return send(finished(state, jid, "paint")["_svg"], "image/svg+xml", "painting.svg", False)


@router.get("/api/jobs/{jid}/process.gif")
async def job_gif(jid: str, state: State):
    return send(finished(state, jid, "paint")["_gif"], "image/gif", "process.gif", False)
