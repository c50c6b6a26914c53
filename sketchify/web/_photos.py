"""Uploads: ``POST /api/photo`` (the photo as the raw request body, ``?name=`` its file name,
for show) checks the bytes, the pixels and that it decodes, and keeps it in memory downscaled
to ``work_side``; ``DELETE /api/photo/{id}`` forgets it. The bytes are decoded from a private
temporary folder that is deleted before the response."""

from __future__ import annotations

import os
import shutil
import tempfile
import unicodedata

from fastapi import APIRouter, Request

from sketchcore.photo import prepare_image

from ._errors import WebError
from ._state import Limits, State
from ._store import Photo

__all__ = ["router", "check_filename", "load_upload", "upload_limit_hint", "UPLOAD_MEMORY_HINT"]

router = APIRouter()

#: what lowers the memory an upload needs: the server decodes at most ``work_side`` px a side,
#: so only a smaller file helps (the page has no ``--max-side``)
UPLOAD_MEMORY_HINT = "upload a smaller photo (fewer pixels)"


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


def upload_limit_hint(limits: Limits) -> str:
    """What lifts the server's pixel limit, for its refusal: on the page, a smaller photo; for
    whoever runs the server, ``Limits.max_pixels`` of :func:`create_app` (``sketchify serve``
    has no option for it; ``--max-pixels`` is the CLI's and does not apply here)."""
    return (f"this server accepts photos of at most {limits.max_pixels:,} pixels: upload a smaller photo "
            "(whoever runs it can raise the limit with create_app(limits=Limits(max_pixels=...)))")


def load_upload(data: bytes, limits: Limits) -> tuple:
    """Decode uploaded bytes with :func:`sketchcore.prepare_image` from a private temporary folder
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
        # the one image preparation of every entry point (sketchcore.prepare_image), as RGB
        img = prepare_image(path, mode="rgb", max_side=limits.work_side, max_pixels=limits.max_pixels,
                            limit_hint=upload_limit_hint(limits), memory_hint=UPLOAD_MEMORY_HINT).image
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return img, original or (img.shape[1], img.shape[0])


async def read_upload(request: Request, limits: Limits) -> bytes:
    """The request body, refused (413) as soon as it is over ``max_upload_bytes``, declared or
    streamed; a form (415) or an empty body (400) is refused too."""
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
    return bytes(buf)


@router.post("/api/photo")
async def upload(request: Request, state: State, name: str | None = None):
    name = check_filename(name)
    data = await read_upload(request, state.limits)
    img, (w0, h0) = await state.in_previews(load_upload, data, state.limits)
    del data
    pid = state.photos.add(Photo(img, name, (w0, h0)))
    return {"id": pid, "name": name, "width": int(w0), "height": int(h0),
            "work_width": int(img.shape[1]), "work_height": int(img.shape[0])}


@router.delete("/api/photo/{pid}")
async def forget(pid: str, state: State):
    if not state.photos.drop(pid):
        raise WebError(404, "unknown or expired photo")
    return {"deleted": pid}
