"""The page and what it needs to know: ``GET /`` the page (its script and style sheet are the
files of ``static/``, mounted at ``/static`` by :func:`create_app`; all local, no CDN) and
``GET /api/info``: the styles (name, one-line description, parameters with their ranges and
which are shown as sliders), paint styles, paper sizes, detail levels and the limits."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter
from fastapi.responses import FileResponse

import sketchify
from sketchify._labels import param_label

from ._paint import PAINT_STYLES
from ._state import Limits, State
from ._svg import DETAIL_LEVELS

__all__ = ["router", "STATIC", "KEY_PARAMS", "style_info", "limits_info"]

router = APIRouter()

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


def style_info() -> list:
    """Every style with its parameters (the model path left out), the sliders marked ``key``."""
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
                           "range": p.describe(), "key": k in KEY_PARAMS.get(st.name, ()),
                           "label": param_label(k)[0], "meaning": param_label(k)[1]})
        out.append({"name": st.name, "description": st.description, "best_for": st.best_for,
                    "params": params})
    return out


def limits_info(limits: Limits) -> dict:
    """The limits the page shows and checks before sending."""
    return {"max_upload_bytes": limits.max_upload_bytes, "max_pixels": limits.max_pixels,
            "work_side": limits.work_side, "paint_strokes": limits.paint_strokes,
            "paint_steps": limits.paint_steps, "paint_size": limits.paint_size,
            "paint_render_width": limits.paint_render_width}


@router.get("/", include_in_schema=False)
async def index():
    return FileResponse(STATIC / "index.html", media_type="text/html")


@router.get("/api/info")
async def info(state: State):
    from vectorize import PAPER_SIZES_MM

    return {"version": sketchify.__version__, "styles": style_info(), "default_style": sketchify.default_style(),
            "paint_styles": [{"name": k, "description": v} for k, v in PAINT_STYLES.items()],
            "papers": {k: list(v) for k, v in PAPER_SIZES_MM.items()},
            "details": list(DETAIL_LEVELS),
            "limits": limits_info(state.limits)}
