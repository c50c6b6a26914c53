"""Previews: ``POST /api/sketch`` ``{"photo", "style", "params", "max_side"}`` answers the
rendered sketch as PNG (a preview with ``max_side``, else the full working size), rendered on
the preview pool, never behind the long jobs."""

from __future__ import annotations

import time

import numpy as np
from fastapi import APIRouter, Request
from fastapi.responses import Response

import sketchify

from ._checks import int_field, json_body, sketch_style
from ._state import State
from ._store import Photo

__all__ = ["router", "encode_png", "render_sketch"]

router = APIRouter()


def encode_png(gray_or_rgb: np.ndarray) -> bytes:
    import cv2

    a = (np.clip(gray_or_rgb, 0, 1) * 255 + 0.5).astype(np.uint8)
    if a.ndim == 3:
        a = cv2.cvtColor(a, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", a, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:  # pragma: no cover
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def render_sketch(photo: Photo, st, over: dict, max_side: int | None) -> tuple:
    """(PNG bytes, width, height, seconds) of ``photo`` drawn in style ``st``."""
    img = photo.at(max_side)
    t0 = time.perf_counter()
    res = sketchify.sketch(img, style=st.name, **over)
    png = encode_png(res.rendered)
    return png, img.shape[1], img.shape[0], time.perf_counter() - t0


@router.post("/api/sketch")
async def sketch(request: Request, state: State):
    body = await json_body(request)
    photo = state.photos.get(body.get("photo"))
    st, over = sketch_style(body)
    max_side = int_field(body, "max_side", None, 16, state.limits.work_side)
    png, w, h, secs = await state.in_previews(render_sketch, photo, st, over, max_side)
    return Response(png, media_type="image/png",
                    headers={"X-Sketch-Width": str(w), "X-Sketch-Height": str(h),
                             "X-Sketch-Seconds": f"{secs:.3f}", "Cache-Control": "no-store"})
