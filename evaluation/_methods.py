"""The one method registry of the evaluation: every method, one named record each.

A :class:`Method` maps a float32 RGB photo in [0, 1] to an :class:`Output`: the rendered drawing
(gray, paper = 1) that a person looks at, optionally a soft edge map (for the boundary
benchmark) and, for vector methods, the SVG with its stroke / segment counts. :data:`METHODS`
holds every style of this toolkit, its vector output re-rendered, and outside baselines
(``cv2.pencilSketch``, ``cv2.stylization``, and the tracers potrace, autotrace centerline and
vtracer run on the same line map as Sketchify's tracer). The runners read the fields they need:

* ``run`` — the comparison report (:func:`evaluation.compare.compare`);
* ``edges`` — the BSDS500 boundary benchmark (:data:`EDGE_METHODS`, :func:`edge_method`): a
  float32 (H, W) edge strength in [0, 1] (brighter = more likely a boundary), with keyword
  parameters for tuning. Soft strengths (not binary maps) are what ODS/OIS/AP are meant for;
* ``drawing`` + ``sketch_name`` — similarity to artist sketches (:data:`SKETCH_METHODS`);
* ``trace`` — the tracer benchmark (:data:`TRACERS`): boolean line map + scratch folder -> SVG.

The DoG-based line drawings (``xdog``, ``fdog``) draw their line on the *dark side* of a
step edge, ``d`` pixels away from it (``d`` ~ 1.2 sigma + the pre-smoothing; see
:func:`filters.dog_line_offset`). For boundary scoring their strength is read ``d`` pixels
towards the dark side (``mode="boundary"``, the default; :func:`filters.recenter_edges`), which
puts the line on the boundary; on 8 BSDS train images this alone lifted FDoG's ODS from 0.52 to
0.61 (``mode="response"`` keeps the raw, displaced line for comparison). The scales were chosen
on the BSDS *train* split with ``benchmarks/tune_bsds.py``.
"""

from __future__ import annotations

import dataclasses
import tempfile
from dataclasses import dataclass
from typing import Callable

import numpy as np

import filters
from sketchcore.checks import as_gray

from . import _tracers

__all__ = ["Output", "Method", "METHODS", "DEFAULT_METHODS", "method_status", "EDGE_METHODS",
           "edge_method", "SKETCH_METHODS", "TRACERS", "dog_line_offset"]

dog_line_offset = filters.dog_line_offset  # its old home; the function lives in filters


@dataclass
class Output:
    """What a method gives for one photo."""

    rendered: np.ndarray  # (H, W) gray, paper = 1
    edges: np.ndarray | None = None  # (H, W) soft boundary strength in [0, 1], or None
    svg: str | None = None
    paths: int | None = None
    segments: int | None = None


@dataclass(frozen=True)
class Method:
    """A registry entry: ``run(photo) -> Output``; ``needs()`` says why it cannot run (or None).

    Optional parts, for the runners that need them: ``edges(photo, **params)`` (a boundary
    benchmark method), ``drawing(photo)`` with its short ``sketch_name`` (the rendered drawing
    alone, for the sketch-likeness scores), ``trace(mask, tmp) -> svg`` (a tracer).
    """

    name: str
    kind: str  # "raster", "vector" or "outside"
    description: str
    run: Callable[[np.ndarray], Output] = dataclasses.field(repr=False)
    needs: Callable[[], str | None] = dataclasses.field(default=lambda: None, repr=False)
    edges: Callable[..., np.ndarray] | None = dataclasses.field(default=None, repr=False)
    drawing: Callable[[np.ndarray], np.ndarray] | None = dataclasses.field(default=None, repr=False)
    sketch_name: str | None = None
    trace: Callable[[np.ndarray, str], str] | None = dataclasses.field(default=None, repr=False)


# --- boundary strengths (photo -> (H, W) in [0, 1])

def _normalize(x: np.ndarray, q: float = 0.999) -> np.ndarray:
    m = float(np.quantile(x, q)) if x.size else 0.0
    return np.clip(x / m, 0, 1).astype(np.float32) if m > 0 else np.zeros_like(x, np.float32)


def _xdog_edges(img, *, mode="boundary", sigma=3.5, k=1.6, **kw):
    if mode == "ink":
        return filters.xdog(img, sigma=sigma, k=k, **kw)
    strength = filters.dog_edge_strength(img, sigma=sigma, k=k)
    if mode == "boundary":
        strength = filters.recenter_edges(strength, img, offset=filters.dog_line_offset(0.0, sigma, 1.0, k),
                                          sigma=sigma)
    return _normalize(strength)


def _fdog_edges(img, *, mode="boundary", gamma=1.0, **kw):
    params = dict(pre_sigma=2.0, sigma_c=2.5, sigma_m=3.0, rho=0.98, phi=30.0, etf_iterations=3) | kw
    if mode == "ink":
        return filters.fdog(img, **params)
    strength = np.maximum(-filters.fdog(img, threshold="none", **params), 0.0)
    if mode == "boundary":
        d = filters.dog_line_offset(params["pre_sigma"], params["sigma_c"], params["rho"])
        strength = filters.recenter_edges(strength, img, offset=d, sigma=params["pre_sigma"])
    return _normalize(strength) ** gamma


def _canny_edges(img, **kw):
    params = dict(sigma=3.5, output="strength") | kw
    return filters.canny(img, **params)


def _sobel_edges(img, **kw):
    params = dict(sigma=3.0) | kw
    return filters.sobel(img, **params)[0]


def _learned_edges(img, *, edges=None, multiscale="off", **kw):
    """The Stage B v2 outline network's fused boundary probability (``edges``: checkpoint path,
    default the shipped ``gan/weights/edges.pt``), as the benchmark expects a soft map."""
    from gan import cached_edge_detector

    scales = (0.5, 1.0, 1.5) if multiscale == "on" else (1.0,)
    return np.clip(cached_edge_detector(edges)(img, scales=scales), 0, 1).astype(np.float32)


def _learned_v1_edges(img, *, model=None, **kw):
    """The outline head of the v1 translator (``model``: checkpoint path, default the shipped
    ``gan/weights/learned.pt``). Soft outline probability."""
    from gan import cached_translator

    return np.clip(cached_translator(model)(img)["outline"], 0, 1).astype(np.float32)


# --- drawings (photo -> rendered gray, paper = 1)

def _gray(img):
    return as_gray(img).astype(np.float32)


def _style_drawing(name, **overrides):
    def drawing(photo):
        import sketchify

        return sketchify.sketch(photo, style=name, **overrides).rendered
    drawing.style = name  # evaluation.cufs --set rebuilds it with the overrides
    return drawing


def learned_tone(img, model=None):
    """The v1 translator's tone head as a drawing (paper = 1); ``model``: checkpoint path."""
    from gan import cached_translator

    return 1.0 - cached_translator(model)(img)["tone"]


def learned_v2_tone(img, edges=None):
    """The tone head on the v2 outline network's encoder as a drawing (paper = 1); ``edges``:
    an outline checkpoint with a tone head (default: the shipped one)."""
    from gan import cached_edge_detector

    return 1.0 - cached_edge_detector(edges).sketch(img)[1]


# --- run(photo) -> Output

def _style(name, edges=None):
    def run(photo):
        import sketchify

        res = sketchify.sketch(photo, style=name)
        return Output(res.rendered, edges(photo) if edges else res.ink)
    return run


def _edge_only(edges):
    def run(photo):
        e = edges(photo)
        return Output((1.0 - e).astype(np.float32), e)
    return run


def _drawing_only(drawing):
    return lambda photo: Output(np.clip(drawing(photo), 0, 1).astype(np.float32), None)


def _needs_model():
    try:
        import torch  # noqa: F401

        from gan import DEFAULT_EDGES, DEFAULT_MODEL
    except ImportError:
        return "torch is not installed (pip install 'sketchify[torch]')"
    for p in (DEFAULT_MODEL, DEFAULT_EDGES):
        if not p.exists():
            return f"the shipped model {p} is missing"
    return None


def _cv2_pencil(photo):
    import cv2

    bgr = (photo[..., ::-1] * 255 + 0.5).astype(np.uint8)
    gray, _ = cv2.pencilSketch(bgr, sigma_s=60, sigma_r=0.07, shade_factor=0.05)
    r = gray.astype(np.float32) / 255.0
    return Output(r, 1.0 - r)


def _cv2_stylization(photo):
    import cv2

    bgr = (photo[..., ::-1] * 255 + 0.5).astype(np.uint8)
    out = cv2.stylization(bgr, sigma_s=60, sigma_r=0.45)
    r = _gray(out[..., ::-1].astype(np.float32) / 255.0)
    return Output(r, None)


def _svg_output(svg, w, h):
    """The re-rendered SVG as an Output (drawing, edges = its ink, the SVG and its counts)."""
    ren = _tracers.render_svg(svg, w, h)
    p, s = _tracers.count_paths_segments(svg)
    r = np.where(ren, 0.0, 1.0).astype(np.float32)
    return Output(r, 1.0 - r, svg, p, s)


def _vector(style):
    def run(photo):
        import sketchify
        import vectorize

        strokes, ink = sketchify.vectorize(photo, style=style)
        svg, _ = vectorize.to_svg(strokes, ink.shape[1], ink.shape[0])
        return _svg_output(svg, ink.shape[1], ink.shape[0])
    return run


def _line_map(photo):
    """The line map every tracer gets: the ``ink`` style, binarized as Sketchify's tracer does."""
    import sketchify
    import vectorize

    return vectorize.binarize(sketchify.sketch(photo, style="ink").ink)


def _traced(trace):
    def run(photo):
        mask = _line_map(photo)
        with tempfile.TemporaryDirectory() as tmp:
            svg = trace(mask, tmp)
        return _svg_output(svg, mask.shape[1], mask.shape[0])
    return run


def _cairo_needed():
    try:
        import cairosvg  # noqa: F401
    except ImportError:
        return "cairosvg is not installed (pip install 'sketchify[render]'); it re-renders SVG"
    return None


def _tracer(name, kind, trace, description):
    """A tracer on the ink style's line map: usable when the tool and cairosvg are installed."""
    return Method(name, kind, description, _traced(trace),
                  lambda: _tracers.tracer_status().get(name) or _cairo_needed(), trace=trace)


def _registry() -> dict[str, Method]:
    pencil, xdog, ink, learned, learned_pencil = (
        _style_drawing(s) for s in ("pencil", "xdog", "ink", "learned", "learned-pencil"))
    m = [
        Method("photo (gray)", "raster", "the plain grayscale photo (a strong SSIM baseline)",
               lambda p: Output(_gray(p), None), drawing=_gray, sketch_name="gray"),
        Method("xdog", "raster", "XDoG (Winnemöller et al. 2012), soft threshold", _style("xdog", _xdog_edges),
               edges=_xdog_edges, drawing=xdog, sketch_name="xdog"),
        Method("fdog", "raster", "flow-based DoG edge strength (Kang et al. 2007)", _edge_only(_fdog_edges),
               edges=_fdog_edges),
        Method("canny", "raster", "Canny edge strength, automatic thresholds", _edge_only(_canny_edges),
               edges=_canny_edges),
        Method("sobel", "raster", "Sobel gradient magnitude", _edge_only(_sobel_edges), edges=_sobel_edges),
        Method("ink", "raster", "the ink style (FDoG line drawing)", _style("ink", _fdog_edges),
               drawing=ink, sketch_name="ink"),
        Method("pencil", "raster", "the pencil style (Lu et al. 2012)", _style("pencil"),
               drawing=pencil, sketch_name="pencil"),
        Method("learned", "raster", "Stage B v2: the outline network's boundary map (shipped model), "
               "drawn as whole strokes", _style("learned", _learned_edges), _needs_model, edges=_learned_edges,
               drawing=learned, sketch_name="learned-lines"),
        Method("learned-pencil", "raster", "the v2 outlines over the learned pencil tone (shared encoder)",
               _style("learned-pencil"), _needs_model, drawing=learned_pencil, sketch_name="learned-pencil"),
        Method("learned v1", "raster", "the v1 translator's outline head (U-Net), for comparison",
               _edge_only(_learned_v1_edges), _needs_model, edges=_learned_v1_edges),
        Method("learned (tone)", "raster", "the tone head on the v2 outline encoder (pencil shading)",
               _drawing_only(learned_v2_tone), _needs_model, drawing=learned_v2_tone, sketch_name="learned-tone"),
        Method("learned v1 (tone)", "raster", "the v1 translator's tone head, for comparison",
               _drawing_only(learned_tone), _needs_model, drawing=learned_tone, sketch_name="learned"),
        Method("ink (vector)", "vector", "ink style -> Sketchify strokes -> SVG, re-rendered",
               _vector("ink"), _cairo_needed),
        Method("cv2.pencilSketch", "outside", "OpenCV's pencil sketch (gray output)", _cv2_pencil),
        Method("cv2.stylization", "outside", "OpenCV's edge-preserving stylization (gray)", _cv2_stylization),
        _tracer("sketchify (trace)", "vector", _tracers.run_sketchify,
                "Sketchify's tracer on the ink style's line map, re-rendered"),
    ]
    m += [_tracer(name, "outside", trace, f"{name} on the ink style's line map, re-rendered")
          for name, trace in (("potrace", _tracers.run_potrace), ("autotrace-centerline", _tracers.run_autotrace),
                              ("vtracer", _tracers.run_vtracer))]
    return {x.name: x for x in m}


#: every method, by name
METHODS: dict[str, Method] = _registry()
DEFAULT_METHODS = ("photo (gray)", "xdog", "canny", "ink", "pencil", "learned", "ink (vector)",
                   "cv2.pencilSketch", "autotrace-centerline")
#: the boundary-benchmark methods: name -> ``edges(photo, **params)``
EDGE_METHODS: dict[str, Callable[..., np.ndarray]] = {n: m.edges for n, m in METHODS.items() if m.edges}
#: the sketch-likeness methods: short name -> ``drawing(photo)`` (gray (H, W), paper = 1)
SKETCH_METHODS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    m.sketch_name: m.drawing for m in METHODS.values() if m.sketch_name}
#: the tracers: name -> ``trace(mask, tmp) -> svg`` (mask: bool (H, W), True = ink)
TRACERS: dict[str, Callable[[np.ndarray, str], str]] = {n: m.trace for n, m in METHODS.items() if m.trace}


def method_status(names) -> dict[str, str | None]:
    """name -> None if the method can run here, else why not."""
    out = {}
    for n in names:
        if n not in METHODS:
            raise ValueError(f"unknown method {n!r}; choose from {', '.join(METHODS)}")
        try:
            out[n] = METHODS[n].needs()
        except Exception as e:  # noqa: BLE001 - a probe must never crash the report
            out[n] = f"cannot check: {e}"
    return out


def edge_method(name: str) -> Callable[..., np.ndarray]:
    """Return the edge method called ``name`` (see :data:`EDGE_METHODS`)."""
    try:
        return EDGE_METHODS[name]
    except KeyError:
        raise ValueError(f"method must be one of {', '.join(map(repr, EDGE_METHODS))}, got {name!r}") from None
