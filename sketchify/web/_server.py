"""The web app of ``sketchify serve`` (FastAPI on uvicorn), built by :func:`create_app`.

Endpoints (every error is JSON ``{"error": message}`` with a 4xx status; 500 only for a bug):

- ``GET /`` the page; ``GET /static/...`` its script and style sheet (all local, no CDN).
- ``GET /api/info`` the styles (name, one-line description, parameters with their ranges and
  which are shown as sliders), paint styles, paper sizes, detail levels and the limits.
- ``POST /api/photo`` the photo as the raw request body (``?name=`` its file name, for show):
  checked (bytes, pixels, decodable), kept in memory downscaled to ``work_side`` and answered
  with ``{"id", "width", "height", ...}``; the bytes are read from a private temporary folder
  that is deleted before the response. ``DELETE /api/photo/{id}`` forgets it.
- ``POST /api/sketch`` ``{"photo", "style", "params", "max_side"}`` -> the rendered sketch as
  PNG (a preview with ``max_side``, else the full working size). Runs on the preview pool.
- ``POST /api/jobs/svg`` ``{"photo", "style", "params", "detail"}`` and ``POST /api/jobs/paint``
  ``{"photo", "strokes", "style", "steps", "size", "seed"}`` queue a long job (202, ``{"id"}``;
  429 when the queue is full); ``GET /api/jobs/{id}`` its state and progress;
  ``DELETE /api/jobs/{id}`` cancels it; ``GET /api/jobs/{id}/svg?paper=a4&pen_mm=0.5``,
  ``/painting.png``, ``/painting.svg`` and ``/process.gif`` its results.
"""

from __future__ import annotations

import asyncio
import collections
import io
import math
import os
import secrets
import shutil
import tempfile
import threading
import time
import unicodedata
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

try:
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from fastapi.responses import FileResponse, JSONResponse, Response
    from fastapi.staticfiles import StaticFiles
    from starlette.exceptions import HTTPException as StarletteHTTPException
except ImportError as exc:  # pragma: no cover - the extra is missing
    raise ImportError("sketchify serve needs the web extra: pip install 'sketchify[web]'") from exc

import sketchify
from ._errors import LOG, WebError, status_of, user_message
from ._jobs import Job, JobQueue, QueueFull

__all__ = ["create_app", "Limits", "KEY_PARAMS", "PAINT_STYLES"]

STATIC = Path(__file__).resolve().parent / "static"

#: the parameters shown as sliders for each style (the others keep their defaults)
KEY_PARAMS = {
    "ink": ["sigma_c", "sigma_m", "tau", "phi", "pre_sigma"],
    "contour": ["sigma_c", "sigma_m", "tau", "phi", "pre_sigma"],
    "shaded": ["sigma_c", "phi", "tone_levels", "tone_weight", "tone_gamma"],
    "pencil": ["kernel_fraction", "line_width", "stroke_gamma", "texture_lambda", "texture_angle"],
    "xdog": ["sigma", "k", "p", "epsilon", "phi"],
    "learned": ["line_low", "line_high", "line_width", "face_low", "face_high"],
    "learned-pencil": ["line_low", "line_high", "line_weight", "tone_weight", "photo_detail", "texture_strength"],
}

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

DETAIL_LEVELS = ("low", "medium", "high")


@dataclass(frozen=True)
class Limits:
    """What the server accepts (the page shows them).

    max_upload_bytes: largest upload; max_pixels: largest decoded photo (decompression-bomb
    guard, checked from the header before decoding); work_side: photos are kept downscaled
    so that their longer side is at most this; preview_side: most ``max_side`` of a preview;
    paint_*: the largest paint job (strokes, steps, canvas side).
    """

    max_upload_bytes: int = 25 * 1024 * 1024
    max_pixels: int = 50_000_000
    work_side: int = 2048
    max_photos: int = 16
    paint_strokes: int = 2000
    paint_steps: int = 2000
    paint_size: int = 256
    paint_render_width: int = 384


# --------------------------------------------------------------------------------------------
# photos kept in memory
# --------------------------------------------------------------------------------------------

@dataclass
class Photo:
    image: np.ndarray  # float32 RGB (H, W, 3) in [0, 1], longer side <= work_side
    name: str
    original: tuple  # (width, height) of the file
    scaled: dict = field(default_factory=dict)  # max_side -> downscaled copy

    def at(self, max_side: int | None) -> np.ndarray:
        h, w = self.image.shape[:2]
        if max_side is None or max(h, w) <= max_side:
            return self.image
        if max_side not in self.scaled:
            import cv2

            s = max_side / max(h, w)
            size = (max(1, round(w * s)), max(1, round(h * s)))
            self.scaled[max_side] = cv2.resize(self.image, size, interpolation=cv2.INTER_AREA)
            while len(self.scaled) > 4:
                self.scaled.pop(next(iter(self.scaled)))
        return self.scaled[max_side]


class PhotoStore:
    """The uploaded photos, in memory only, the least recently used dropped first."""

    def __init__(self, max_photos: int):
        self.max_photos = max_photos
        self._photos: collections.OrderedDict[str, Photo] = collections.OrderedDict()
        self._lock = threading.Lock()

    def add(self, photo: Photo) -> str:
        pid = secrets.token_urlsafe(16)
        with self._lock:
            self._photos[pid] = photo
            while len(self._photos) > self.max_photos:
                self._photos.popitem(last=False)
        return pid

    def get(self, pid) -> Photo:
        with self._lock:
            if not isinstance(pid, str) or pid not in self._photos:
                raise WebError(404, "unknown or expired photo: upload it again")
            self._photos.move_to_end(pid)
            return self._photos[pid]

    def drop(self, pid: str) -> bool:
        with self._lock:
            return self._photos.pop(pid, None) is not None


# --------------------------------------------------------------------------------------------
# checks of what the page sends
# --------------------------------------------------------------------------------------------

def check_filename(name) -> str:
    """The upload's file name, for show only (never used as a path): a plain name of at most
    255 characters without folders or control characters; else a 400."""
    if name is None or name == "":
        return "photo"
    if not isinstance(name, str):
        raise WebError(400, "the file name must be text")
    if len(name) > 255:
        raise WebError(400, f"the file name is too long ({len(name)} characters, at most 255)")
    if any(unicodedata.category(c) in ("Cc", "Cf", "Zl", "Zp") for c in name):
        raise WebError(400, "the file name contains control characters; rename the file")
    if "/" in name or "\\" in name or name.strip(". ") == "":
        raise WebError(400, f"the file name must be a plain file name, without folders: {name[:80]!r}")
    return name


def _obj(body, name: str) -> dict:
    if not isinstance(body, dict):
        raise WebError(400, f"{name} must be a JSON object")
    return body


def _int_field(body: dict, key: str, default, lo: int, hi: int, what: str | None = None):
    v = body.get(key, default)
    if v is None:
        return None
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise WebError(400, f"{what or key} must be an integer in [{lo}, {hi}], got {v!r}")
    return v


def style_overrides(style_name, params) -> tuple:
    """(Style, overrides) from the page's JSON, every value checked by ``Style.check`` (its
    ValueError names the parameter and the range: a 400)."""
    if not isinstance(style_name, str) or style_name not in sketchify.STYLES:
        raise WebError(400, f"style must be one of {', '.join(sketchify.STYLES)}, got {style_name!r}")
    st = sketchify.STYLES[style_name]
    params = _obj({} if params is None else params, "params")
    over = {}
    for k, v in params.items():
        p = st.ranges.get(k)
        kind = getattr(p, "kind", None)
        if kind == "model":
            if v is not None:
                raise WebError(400, f"{k} cannot be set from the web page (the shipped model is used)")
            continue
        if kind == "int" and isinstance(v, float) and v.is_integer():
            v = int(v)
        elif kind == "weights" and isinstance(v, list):
            v = tuple(v)
        if isinstance(v, bool) or not isinstance(v, (int, float, str, tuple)):
            raise WebError(400, f"{k} must be a number or an option, got {v!r}")
        over[k] = v
    try:
        st.ready(over)  # checks the values, and loads a learned style's model once
    except ValueError as exc:
        raise WebError(400, str(exc)) from exc
    return st, over


def _encode_png(gray_or_rgb: np.ndarray) -> bytes:
    import cv2

    a = (np.clip(gray_or_rgb, 0, 1) * 255 + 0.5).astype(np.uint8)
    if a.ndim == 3:
        a = cv2.cvtColor(a, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", a, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:  # pragma: no cover
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def pen_width_px(paper: str, pen_mm: float, width: int, height: int, margin_mm: float = 10.0) -> float:
    """The ``stroke_width`` (source pixels) that draws ``pen_mm`` wide on ``paper`` once the
    drawing is fitted inside the margins as :func:`vectorize.to_svg` fits it."""
    from vectorize import PAPER_SIZES_MM

    pw, ph = PAPER_SIZES_MM[paper]
    if (width > height) != (pw > ph):
        pw, ph = ph, pw
    mm_per_px = min((pw - 2 * margin_mm) / width, (ph - 2 * margin_mm) / height)
    return pen_mm / mm_per_px


# --------------------------------------------------------------------------------------------
# the work (runs on the preview pool or a job worker)
# --------------------------------------------------------------------------------------------

#: what lowers the memory an upload needs: the server decodes at most ``work_side`` px a side,
#: so only a smaller file helps (the page has no ``--max-side``)
UPLOAD_MEMORY_HINT = "upload a smaller photo (fewer pixels)"


def upload_limit_hint(limits: Limits) -> str:
    """What lifts the server's pixel limit, for its refusal: on the page, a smaller photo; for
    whoever runs the server, ``Limits.max_pixels`` of :func:`create_app` (``sketchify serve``
    has no option for it; ``--max-pixels`` is the CLI's and does not apply here)."""
    return (f"this server accepts photos of at most {limits.max_pixels:,} pixels: upload a smaller photo "
            "(whoever runs it can raise the limit with create_app(limits=Limits(max_pixels=...)))")


def load_upload(data: bytes, limits: Limits) -> tuple:
    """Decode uploaded bytes with :func:`sketchify.load_image` from a private temporary folder
    (mode 0700) that is removed before this returns. Returns (image, (width, height))."""
    tmp = tempfile.mkdtemp(prefix="sketchify-web-")
    try:
        path = os.path.join(tmp, "upload")
        with open(path, "wb") as fh:
            fh.write(data)
        from PIL import Image

        try:  # the original size, from the header only (load_image checks it again)
            with Image.open(path) as im:
                original = im.size
        except Exception:
            original = None
        img = sketchify.load_image(path, max_pixels=limits.max_pixels, max_side=limits.work_side,
                                   limit_hint=upload_limit_hint(limits), memory_hint=UPLOAD_MEMORY_HINT)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    img = np.ascontiguousarray(img[..., :3], dtype=np.float32)
    return img, original or (img.shape[1], img.shape[0])


def render_sketch(photo: Photo, st, over: dict, max_side: int | None) -> tuple:
    img = photo.at(max_side)
    t0 = time.perf_counter()
    res = sketchify.sketch(img, style=st.name, **over)
    png = _encode_png(res.rendered)
    return png, img.shape[1], img.shape[0], time.perf_counter() - t0


def svg_work(job: Job, photo: Photo, st, over: dict, detail: str) -> dict:
    job.report(None, f"tracing the {st.name} drawing")
    img = photo.image
    t0 = time.perf_counter()
    # the style's parameters apart from the tracer's options (both have a min_length)
    strokes, _ink = sketchify.vectorize(img, style=st.name, detail=detail, params=over)
    job.report(None, "writing SVG")
    h, w = img.shape[:2]
    from vectorize import to_svg

    _text, rep = to_svg(strokes, w, h)
    return {"_strokes": strokes, "width": w, "height": h, "segments": len(strokes),
            "paths": int(rep.get("paths", 0)), "seconds": round(time.perf_counter() - t0, 3)}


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


def paint_work(job: Job, photo: Photo, opts: dict, width: int = 384) -> dict:
    job.report(0.0, "starting")
    img = photo.at(max(256, opts["size"] * 2))
    painting = _paint_with_progress(job, img, **opts)
    job.report(0.92, "rendering the painting and its process, stroke by stroke")
    tmp = tempfile.mkdtemp(prefix="sketchify-web-")
    try:
        png, gif, svg = (os.path.join(tmp, n) for n in ("p.png", "p.gif", "p.svg"))
        every = max(1, opts["strokes"] // 30)  # about 30 frames
        sketchify.save_painting(png, painting, width=width, animation=gif, frames_every=every)
        sketchify.save_painting(svg, painting, width=width)
        out = {n: Path(p).read_bytes() for n, p in (("_png", png), ("_gif", gif), ("_svg", svg))}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    l1 = painting.info.get("final_l1", painting.info.get("l1"))
    out.update(strokes=opts["strokes"], steps=opts["steps"],
               seconds=round(float(painting.info.get("seconds", 0.0)), 2))
    if isinstance(l1, (int, float)) and math.isfinite(l1):
        out["l1"] = round(float(l1), 4)
    return out


# --------------------------------------------------------------------------------------------
# the app
# --------------------------------------------------------------------------------------------

def style_info() -> list:
    out = []
    for st in sketchify.STYLES.values():
        params = []
        for k, default in st.params.items():
            p = st.ranges.get(k)
            if p is None or p.kind in ("model",):
                continue
            params.append({"name": k, "default": list(default) if isinstance(default, tuple) else default,
                           "kind": p.kind, "lo": p.lo, "hi": p.hi, "lo_open": p.lo_open,
                           "hi_open": p.hi_open, "options": list(p.options), "unit": p.unit,
                           "range": p.describe(), "key": k in KEY_PARAMS.get(st.name, ())})
        out.append({"name": st.name, "description": st.description, "best_for": st.best_for,
                    "params": params})
    return out


def create_app(*, limits: Limits | None = None, job_workers: int = 1, max_queued: int = 8,
               preview_workers: int | None = None):
    """The FastAPI app. ``job_workers`` threads run the long jobs (at most ``max_queued``
    waiting or running); ``preview_workers`` threads (default: the CPU count) render previews,
    apart from the jobs, so previews stay responsive while a painting runs."""
    limits = limits or Limits()
    photos = PhotoStore(limits.max_photos)
    jobs = JobQueue(workers=job_workers, max_queued=max_queued)
    previews = ThreadPoolExecutor(max_workers=preview_workers or os.cpu_count() or 2,
                                  thread_name_prefix="sketchify-preview")

    from contextlib import asynccontextmanager

    @asynccontextmanager
    async def lifespan(app):
        yield
        jobs.shutdown()
        previews.shutdown(wait=False, cancel_futures=True)

    app = FastAPI(title="Sketchify", version=sketchify.__version__, lifespan=lifespan,
                  docs_url="/api/docs", redoc_url=None, openapi_url="/api/openapi.json")
    app.state.photos, app.state.jobs, app.state.limits = photos, jobs, limits

    def err(status: int, message: str):
        return JSONResponse({"error": message}, status_code=status)

    @app.exception_handler(WebError)
    async def _web_error(request, exc: WebError):
        return err(exc.status, exc.message)

    @app.exception_handler(RequestValidationError)
    async def _validation(request, exc):
        parts = []
        for e in exc.errors()[:3]:
            loc = ".".join(str(x) for x in e.get("loc", ()) if x != "body")
            parts.append(f"{loc}: {e.get('msg')}" if loc else str(e.get("msg")))
        return err(422, "bad request: " + "; ".join(parts))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request, exc):
        msg = {404: "not found", 405: "method not allowed"}.get(exc.status_code, str(exc.detail))
        return err(exc.status_code, msg)

    @app.exception_handler(Exception)
    async def _any(request, exc):
        return err(status_of(exc), user_message(exc))

    async def in_pool(pool, fn, *args):
        try:
            return await asyncio.wrap_future(pool.submit(fn, *args))
        except WebError:
            raise
        except Exception as exc:
            raise WebError(status_of(exc), user_message(exc)) from exc

    async def json_body(request: Request) -> dict:
        n = request.headers.get("content-length", "")
        if (n.isdigit() and int(n) > 64 * 1024) or len(await request.body()) > 64 * 1024:
            raise WebError(413, "request body too large")
        try:
            body = await request.json()
        except Exception:
            raise WebError(400, "the request body must be JSON") from None
        return _obj(body, "the request body")

    # ---- the page -------------------------------------------------------------------------
    @app.get("/", include_in_schema=False)
    async def index():
        return FileResponse(STATIC / "index.html", media_type="text/html")

    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    @app.get("/api/info")
    async def info():
        from vectorize import PAPER_SIZES_MM

        return {"version": sketchify.__version__, "styles": style_info(), "default_style": sketchify.default_style(),
                "paint_styles": [{"name": k, "description": v} for k, v in PAINT_STYLES.items()],
                "papers": {k: list(v) for k, v in PAPER_SIZES_MM.items()},
                "details": list(DETAIL_LEVELS),
                "limits": {"max_upload_bytes": limits.max_upload_bytes, "max_pixels": limits.max_pixels,
                           "work_side": limits.work_side, "paint_strokes": limits.paint_strokes,
                           "paint_steps": limits.paint_steps, "paint_size": limits.paint_size}}

    # ---- photos ---------------------------------------------------------------------------
    @app.post("/api/photo")
    async def upload(request: Request, name: str | None = None):
        name = check_filename(name)
        declared = request.headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > limits.max_upload_bytes:
            raise WebError(413, f"the file is too large ({int(declared):,} bytes; at most "
                                f"{limits.max_upload_bytes:,})")
        if request.headers.get("content-type", "").startswith("multipart/"):
            raise WebError(415, "send the photo itself as the request body (not a form): "
                                "curl --data-binary @photo.jpg")
        buf = bytearray()
        async for chunk in request.stream():
            buf += chunk
            if len(buf) > limits.max_upload_bytes:
                raise WebError(413, f"the file is too large (more than {limits.max_upload_bytes:,} bytes)")
        if not buf:
            raise WebError(400, "the upload is empty: pick a photo")
        img, (w0, h0) = await in_pool(previews, load_upload, bytes(buf), limits)
        del buf
        pid = photos.add(Photo(img, name, (w0, h0)))
        return {"id": pid, "name": name, "width": int(w0), "height": int(h0),
                "work_width": int(img.shape[1]), "work_height": int(img.shape[0])}

    @app.delete("/api/photo/{pid}")
    async def forget(pid: str):
        if not photos.drop(pid):
            raise WebError(404, "unknown or expired photo")
        return {"deleted": pid}

    # ---- previews -------------------------------------------------------------------------
    @app.post("/api/sketch")
    async def sketch(request: Request):
        body = await json_body(request)
        photo = photos.get(body.get("photo"))
        st, over = style_overrides(body.get("style") or sketchify.default_style(), body.get("params"))
        max_side = _int_field(body, "max_side", None, 16, limits.work_side)
        png, w, h, secs = await in_pool(previews, render_sketch, photo, st, over, max_side)
        return Response(png, media_type="image/png",
                        headers={"X-Sketch-Width": str(w), "X-Sketch-Height": str(h),
                                 "X-Sketch-Seconds": f"{secs:.3f}", "Cache-Control": "no-store"})

    # ---- long jobs ------------------------------------------------------------------------
    def queue(kind, fn, *args):
        try:
            job = jobs.submit(kind, lambda j: fn(j, *args))
        except QueueFull as exc:
            raise WebError(429, str(exc)) from None
        return JSONResponse(job.public(jobs.position(job)), status_code=202)

    @app.post("/api/jobs/svg")
    async def svg_job(request: Request):
        body = await json_body(request)
        photo = photos.get(body.get("photo"))
        st, over = style_overrides(body.get("style") or sketchify.default_style(), body.get("params"))
        detail = body.get("detail", "medium")
        if detail not in DETAIL_LEVELS:
            raise WebError(400, f"detail must be one of {', '.join(DETAIL_LEVELS)}, got {detail!r}")
        return queue("svg", svg_work, photo, st, over, detail)

    @app.post("/api/jobs/paint")
    async def paint_job(request: Request):
        body = await json_body(request)
        photo = photos.get(body.get("photo"))
        style = body.get("style", "medium")
        if style not in PAINT_STYLES:
            raise WebError(400, f"style must be one of {', '.join(PAINT_STYLES)}, got {style!r}")
        opts = dict(strokes=_int_field(body, "strokes", min(300, limits.paint_strokes), 1, limits.paint_strokes),
                    steps=_int_field(body, "steps", min(300, limits.paint_steps), 0, limits.paint_steps),
                    size=_int_field(body, "size", min(128, limits.paint_size), 16, limits.paint_size),
                    seed=_int_field(body, "seed", 0, 0, 2**31 - 1), style=style)
        try:
            import torch  # noqa: F401
        except ImportError:
            raise WebError(501, "painting needs PyTorch, which this server does not have: "
                                "pip install 'sketchify[torch]'") from None
        return queue("paint", paint_work, photo, opts, limits.paint_render_width)

    def job_or_404(jid: str) -> Job:
        job = jobs.get(jid)
        if job is None:
            raise WebError(404, "unknown or expired job")
        return job

    def finished(jid: str, kind: str) -> dict:
        job = job_or_404(jid)
        if job.kind != kind:
            raise WebError(404, f"job {jid} is not a {kind} job")
        if job.state != "done":
            raise WebError(409, f"the job is {job.state}" + (f": {job.error}" if job.error else ""))
        return job.result

    @app.get("/api/jobs/{jid}")
    async def job_state(jid: str):
        job = job_or_404(jid)
        return job.public(jobs.position(job))

    @app.delete("/api/jobs/{jid}")
    async def job_cancel(jid: str):
        job = job_or_404(jid)
        jobs.cancel(job)
        return job.public(jobs.position(job))

    def send(data: bytes, media: str, filename: str, attach: bool):
        headers = {"Cache-Control": "no-store"}
        if attach:
            headers["Content-Disposition"] = f'attachment; filename="{filename}"'
        return Response(data, media_type=media, headers=headers)

    @app.get("/api/jobs/{jid}/svg")
    async def job_svg(jid: str, paper: str = "none", pen_mm: float | None = None, download: int = 0):
        from vectorize import PAPER_SIZES_MM, to_svg

        res = finished(jid, "svg")
        if paper != "none" and paper not in PAPER_SIZES_MM:
            raise WebError(400, f"paper must be none or one of {', '.join(PAPER_SIZES_MM)}, got {paper!r}")
        kw = {}
        if paper != "none":
            kw["paper"] = paper
        if pen_mm is not None:
            if not (math.isfinite(pen_mm) and 0.05 <= pen_mm <= 10):
                raise WebError(400, f"pen_mm must be a width in [0.05, 10] mm, got {pen_mm!r}")
            if paper == "none":
                raise WebError(400, "a pen width in mm needs a paper size (pick one)")
            kw["stroke_width"] = pen_width_px(paper, pen_mm, res["width"], res["height"])
        text, _ = to_svg(res["_strokes"], res["width"], res["height"], **kw)
        return send(text.encode(), "image/svg+xml", "sketch.svg", bool(download))

    @app.get("/api/jobs/{jid}/painting.png")
    async def job_png(jid: str):
        return send(finished(jid, "paint")["_png"], "image/png", "painting.png", False)

    @app.get("/api/jobs/{jid}/painting.svg")
    async def job_paint_svg(jid: str):
        return send(finished(jid, "paint")["_svg"], "image/svg+xml", "painting.svg", False)

    @app.get("/api/jobs/{jid}/process.gif")
    async def job_gif(jid: str):
        return send(finished(jid, "paint")["_gif"], "image/gif", "process.gif", False)

    return app
