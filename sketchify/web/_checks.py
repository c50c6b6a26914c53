"""Checks of what the page sends (a JSON body, integer fields, a style with its parameters):
each bad value is a :class:`WebError` 400 (413 for a body that is too large) that names it."""

from __future__ import annotations

from fastapi import Request

import sketchify

from ._errors import WebError

__all__ = ["MAX_JSON_BYTES", "json_body", "as_object", "int_field", "style_overrides", "sketch_style"]

#: the largest JSON request body
MAX_JSON_BYTES = 64 * 1024


async def json_body(request: Request) -> dict:
    """The request's JSON object (at most :data:`MAX_JSON_BYTES`)."""
    n = request.headers.get("content-length", "")
    if (n.isdigit() and int(n) > MAX_JSON_BYTES) or len(await request.body()) > MAX_JSON_BYTES:
        raise WebError(413, "request body too large")
    try:
        body = await request.json()
    except Exception:
        raise WebError(400, "the request body must be JSON") from None
    return as_object(body, "the request body")


def as_object(body, name: str) -> dict:
    if not isinstance(body, dict):
        raise WebError(400, f"{name} must be a JSON object")
    return body


def int_field(body: dict, key: str, default, lo: int, hi: int, what: str | None = None):
    """``body[key]`` (else ``default``) as an integer in [lo, hi]; None stays None."""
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
    params = as_object({} if params is None else params, "params")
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


def sketch_style(body: dict) -> tuple:
    """(Style, overrides) of a request body's ``style`` (default: the default style) and
    ``params``."""
    return style_overrides(body.get("style") or sketchify.default_style(), body.get("params"))
