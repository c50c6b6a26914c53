"""Named sketch styles: documented parameter sets over the Stage A filters."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import filters

from ._learned import learned_render, prepare_learned
from sketchcore.checks import (SIGMA_MAX, check_in, check_int, check_range, check_seed,
                             check_weights)

__all__ = ["Style", "Param", "STYLES", "get_style", "DEFAULT_REFINE_STEPS", "default_style", "parse_overrides",
           "check_model_path"]


@dataclass(frozen=True)
class Param:
    """The accepted values of one style parameter (what ``--set KEY=VALUE`` may give).

    ``kind`` is ``"real"`` (a finite number from ``lo`` to ``hi``; ``lo_open``/``hi_open``
    exclude the ends), ``"int"`` (an integer in ``[lo, hi]``), ``"option"`` (one of
    ``options``), ``"weights"`` (three non-negative numbers), ``"seed"`` (an integer in
    [0, 2**63 - 1] or a ``numpy.random.Generator``) or ``"model"`` (None or a checkpoint path).
    A wrong type or a value out of range is a ``ValueError`` naming the parameter.
    """

    kind: str
    lo: float = 0.0
    hi: float = 0.0
    lo_open: bool = False
    hi_open: bool = False
    options: tuple = ()
    unit: str = ""

    def check(self, name: str, value):
        if self.kind == "real":
            check_range(value, name, self.lo, self.hi, lo_open=self.lo_open, hi_open=self.hi_open)
        elif self.kind == "int":
            check_int(value, name, int(self.lo), int(self.hi))
        elif self.kind == "option":
            check_in(value, name, self.options)
        elif self.kind == "weights":
            check_weights(value, name)
        elif self.kind == "seed":
            check_seed(value, name)
        elif self.kind == "model":
            if value is not None:
                check_model_path(name, value)
        else:  # pragma: no cover - a programming error in the table
            raise AssertionError(self.kind)
        return value

    def describe(self) -> str:
        """The range in words, e.g. ``(0, 64] px``."""
        def f(x):
            return str(int(x)) if float(x).is_integer() else f"{x:g}"

        if self.kind == "real":
            rng = f"{'(' if self.lo_open else '['}{f(self.lo)}, {f(self.hi)}{')' if self.hi_open else ']'}"
        elif self.kind == "int":
            rng = f"integer in [{f(self.lo)}, {f(self.hi)}]"
        elif self.kind == "option":
            rng = "one of " + ", ".join(map(repr, self.options))
        elif self.kind == "weights":
            rng = "3 numbers in [0, 1e6], positive sum"
        elif self.kind == "seed":
            rng = "integer in [0, 2**63 - 1]"
        else:
            rng = "None or a checkpoint path"
        return f"{rng} {self.unit}".strip()


def check_model_path(name: str, value) -> None:
    """A checkpoint path given for parameter ``name``: a non-empty path of a readable regular
    file that starts like a PyTorch checkpoint (a zip archive or a pickle). Checked whether or
    not the style's settings will load it; what is inside is checked when it loads. Raises a
    ValueError naming the parameter and the value."""
    if not isinstance(value, (str, os.PathLike)) or not str(value).strip():
        raise ValueError(f"{name} must be None (the shipped model) or a checkpoint path, got {value!r}")
    shown = f"{name}={str(value)!r}"
    try:
        if not os.path.exists(value):
            raise ValueError(f"{shown}: no such file")
        if not os.path.isfile(value):
            raise ValueError(f"{shown}: not a regular file")
        with open(value, "rb") as f:
            head = f.read(4)
    except (OSError, ValueError) as e:
        if isinstance(e, ValueError) and str(e).startswith(shown):
            raise
        raise ValueError(f"{shown}: cannot be read ({getattr(e, 'strerror', None) or e})") from None
    if not (head.startswith(b"PK\x03\x04") or head[:1] == b"\x80"):
        raise ValueError(f"{shown}: not a PyTorch checkpoint (a sketchify model file, .pt)")


def _real(lo, hi, unit="", *, lo_open=False, hi_open=False):
    return Param("real", lo, hi, lo_open, hi_open, unit=unit)


def _sigma(allow_zero=False):
    return _real(0.0, SIGMA_MAX, "px", lo_open=not allow_zero)


#: the ranges of the filters' parameters (the filters check the same ones, see their docs)
_FDOG = dict(sigma_c=_sigma(), rho=_real(0, 1), sigma_m=_sigma(True), tau=_real(0, 1),
             phi=_real(0, 1e4, lo_open=True), pre_sigma=_sigma(True),
             etf_radius=Param("int", 1, 64, unit="px"), etf_iterations=Param("int", 0, 50),
             threshold=Param("option", options=("soft", "hard", "none")),
             flow_field=Param("option", options=("etf", "tensor")), tensor_sigma=_sigma(),
             along=Param("option", options=("trace", "atrous")))
#: the ink and shaded styles' flow (2026-12-20): the smoothed structure tensor and the along-flow
#: cascade instead of the paper's ETF and traced curves, 6.3x faster on BSDS500 photos and F
#: 0.500 against 0.485 on the first 20 train photos (docs/results.md, "The ink style's flow");
#: ``--set flow_field=etf --set along=trace`` gives the paper's filter
_FAST_FLOW = dict(flow_field="tensor", tensor_sigma=2.0, along="atrous")
_PENCIL = dict(kernel_fraction=_real(1e-3, 0.5, "of the longer side"),
               line_width=_real(0, 16, "px", lo_open=True), stroke_gamma=_real(0, 10, lo_open=True),
               directions=Param("int", 2, 64), weights=Param("weights"),
               texture_lambda=_real(0, 100, lo_open=True), texture_angle=_real(-360, 360, "degrees"),
               tone_blur=_sigma(True), rng=Param("seed"))
_XDOG = dict(sigma=_sigma(), k=_real(1, 10, "(k * sigma <= 256 px)", lo_open=True), p=_real(0, 1000),
             epsilon=_real(-1000, 1000), phi=_real(0, 1e4, lo_open=True),
             threshold=Param("option", options=("soft", "hard")))
_TONE = dict(tone_levels=Param("int", 0, 256, unit="(0 = no quantisation, else >= 2)"),
             tone_weight=_real(0, 1), tone_gamma=_real(0, 100, lo_open=True))
_LEARNED = dict(model=Param("model"), edges=Param("model"), line_low=_real(0, 1), line_high=_real(0, 1),
                gap=_real(0, 64, "px"), min_length=_real(0, 10000, "px"), line_width=_real(0, 8, "px"),
                multiscale=Param("option", options=("off", "on")), tone_weight=_real(0, 1),
                nms=Param("option", options=("ridge", "gradient")),
                lines=Param("option", options=("auto", "artist", "boundary", "both")),
                faces=Param("option", options=("auto", "off")),
                render=Param("option", options=("pen", "disc")),
                texture=Param("option", options=("graphite", "flat")),
                face_low=_real(0, 1), face_high=_real(0, 1), line_weight=_real(0, 1),
                photo_detail=_real(0, 4), texture_strength=_real(0, 1),
                face_width=_real(32, 1024, "px"))


def _check_tone(p):
    if p.get("tone_levels") == 1:
        raise ValueError("tone_levels must be 0 (no quantisation) or in [2, 256], got 1")


def _check_learned(p):
    if not p["line_low"] < p["line_high"]:
        raise ValueError(f"need 0 <= line_low < line_high <= 1, got {p['line_low']!r}, {p['line_high']!r}")
    if "face_low" in p and not p["face_low"] < p["face_high"]:
        raise ValueError(f"need 0 <= face_low < face_high <= 1, got {p['face_low']!r}, {p['face_high']!r}")


@dataclass(frozen=True)
class Style:
    """A named sketch style.

    Attributes:
        name: the preset's name (``--style NAME``).
        description: one line for ``sketchify styles``.
        params: default parameters; any of them can be overridden per call.
        render: ``render(image, **params) -> ink`` with image float32 RGB [0, 1] and ink
            float32 (H, W) in [0, 1].
        best_for: what the style is good at.
        ranges: parameter name -> :class:`Param`, the accepted values of every parameter
            (``describe_params()`` lists them; ``sketchify styles --params``).
        validate: optional check of the parameters together (e.g. ``line_low < line_high``).
        prepare: optional ``prepare(params)`` that loads what the style needs (the learned
            styles load their model), so a batch fails before any work, not on the first photo.
    """

    name: str
    description: str
    params: dict
    render: Callable[..., np.ndarray] = field(repr=False)
    best_for: str = ""
    ranges: dict = field(default_factory=dict, repr=False)
    validate: Callable[[dict], None] | None = field(default=None, repr=False)
    prepare: Callable[[dict], None] | None = field(default=None, repr=False)

    def ready(self, overrides: dict | None = None) -> dict:
        """:meth:`check` the parameters, then ``prepare`` them (e.g. load the model): what
        a batch calls once before any photo. Raises ValueError (a missing extra or a bad
        model file included) with the reason."""
        params = self.check(overrides)
        if self.prepare is not None:
            self.prepare(params)
        return params

    def check(self, overrides: dict | None = None) -> dict:
        """The style's parameters with ``overrides`` applied, every one checked (cheap: no
        image is touched). Unknown names, wrong types and values out of range raise a
        ``ValueError`` that names the parameter, the accepted range and the value."""
        overrides = dict(overrides or {})
        unknown = sorted(set(overrides) - set(self.params), key=str)
        if unknown:
            raise ValueError(
                f"unknown parameter(s) {', '.join(map(repr, unknown))} for style {self.name!r}"
                f"{did_you_mean(unknown[0], self.params)}; valid: {', '.join(sorted(self.params))}"
            )
        params = {**self.params, **overrides}
        for k in overrides:
            if k in self.ranges:
                self.ranges[k].check(k, params[k])
        if self.validate is not None:
            self.validate(params)
        return params

    def describe_params(self) -> list[str]:
        """One line per parameter: ``name=default  range``."""
        return [f"{k}={v!r}  {self.ranges[k].describe() if k in self.ranges else ''}".rstrip()
                for k, v in self.params.items()]


def _ink(img, **p):
    return filters.fdog(img, **p)


def _pencil(img, **p):
    return filters.pencil(img, **p)


def _contour(img, **p):
    return filters.fdog(img, **p)


def _xdog(img, **p):
    return filters.xdog(img, **p)


def _shaded(img, *, tone_levels, tone_weight, tone_gamma, **p):
    lines = filters.fdog(img, **p)
    tone = filters.tone_map(img, levels=tone_levels, gamma=tone_gamma)
    return 1.0 - (1.0 - lines) * (1.0 - tone_weight * tone)


STYLES: dict[str, Style] = {
    s.name: s
    for s in [
        Style(
            "ink",
            "clean pen lines: flow-based DoG (Kang et al. 2007) along the structure-tensor flow",
            dict(sigma_c=1.0, rho=0.995, sigma_m=3.0, tau=0.5, phi=40.0, pre_sigma=0.8,
                 etf_radius=5, etf_iterations=2, threshold="soft", **_FAST_FLOW),
            _ink,
            "portraits and objects; the default line extractor, good input for vectorizing",
            _FDOG,
        ),
        Style(
            "pencil",
            "graphite pencil drawing: directional strokes and textured tone (Lu et al. 2012)",
            dict(kernel_fraction=1 / 30, line_width=1.0, stroke_gamma=1.0,
                 weights=(52.0, 37.0, 11.0), texture_lambda=0.2, texture_angle=50.0, rng=0),
            _pencil,
            "landscapes, buildings and faces when you want shading, not only lines",
            _PENCIL,
        ),
        Style(
            "contour",
            "sparse bold outlines: FDoG at a coarse scale on a smoothed photo, steep threshold",
            dict(sigma_c=1.5, rho=0.985, sigma_m=4.0, tau=0.5, phi=120.0, pre_sigma=2.0,
                 etf_radius=6, etf_iterations=2, threshold="soft"),
            _contour,
            "colouring-book outlines and pen-plotter line art with few strokes",
            _FDOG,
        ),
        Style(
            "xdog",
            "bold graphic ink with filled darks: XDoG soft thresholding (Winnemöller et al. 2012)",
            dict(sigma=0.9, k=1.6, p=25.0, epsilon=0.35, phi=12.0, threshold="soft"),
            _xdog,
            "high-contrast, comic-like renderings",
            _XDOG,
        ),
        Style(
            "shaded",
            "ink lines over three soft tone levels (FDoG + guided-filter tone map)",
            dict(sigma_c=1.0, rho=0.995, sigma_m=3.0, tau=0.5, phi=40.0, pre_sigma=0.8,
                 etf_radius=5, etf_iterations=2, threshold="soft", **_FAST_FLOW, tone_levels=4,
                 tone_weight=0.45, tone_gamma=1.3),
            _shaded,
            "illustrations that need light and shade with clean lines",
            {**_FDOG, **_TONE},
            _check_tone,
        ),
        Style(
            "learned",
            "Stage B v2: a pixel-difference network's object outlines (trained on BSDS500 human "
            "boundaries) and, in every face it finds, the lines artists draw (a line head trained "
            "on CUFS sketches, the face enlarged until its features show), drawn as pen strokes: "
            "anti-aliased, weighted by confidence, tapered",
            # line_low / line_high chosen on BSDS train and the CUFS training pairs (2026-12-18):
            # 0.2 / 0.5 keeps more of a face (CUFS edge F 0.542 against 0.513) at the same BSDS
            # drawing F (0.737 against 0.738); docs/experiments/2026-12-18-edges-v2-upright-shipped.md
            dict(model=None, edges=None, line_low=0.2, line_high=0.5, gap=6.0, min_length=10.0,
                 line_width=1.0, multiscale="off", tone_weight=0.0, nms="ridge", lines="auto",
                 faces="auto", render="pen", texture="flat", face_low=0.1, face_high=0.3,
                 line_weight=1.0, photo_detail=0.0, texture_strength=1.0, face_width=160.0),
            learned_render,
            "portraits (the features artists draw) and scenes (outlines without texture clutter); vector output",
            _LEARNED,
            _check_learned,
            prepare_learned,
        ),
        # nms: "ridge" draws the outlines more whole (BSDS train drawing F 0.738 against 0.687,
        # CUFS edge F 0.513 against 0.447), but under the pencil tone it lowers the SSIM to the
        # artists' sketches (CUFS train 0.623 against 0.632), which is what learned-pencil is for
        Style(
            "learned-pencil",
            "the learned lines over a learned pencil tone (a decoder on the same encoder, trained on "
            "artist sketches) drawn as graphite strokes on paper grain",
            dict(model=None, edges=None, line_low=0.3, line_high=0.6, gap=6.0, min_length=10.0,
                 line_width=0.5, multiscale="off", tone_weight=0.9, nms="gradient", lines="auto",
                 faces="auto", render="pen", texture="graphite", face_low=0.1, face_high=0.3,
                 line_weight=0.35, photo_detail=0.5, texture_strength=0.65, face_width=160.0),
            learned_render,
            "portraits and faces with shading: the highest SSIM to the artists' sketches of every style on CUFS",
            _LEARNED,
            _check_learned,
            prepare_learned,
        ),
    ]
}

#: gradient refinement steps that vector output uses by default, per style (0 = none)
DEFAULT_REFINE_STEPS = {"learned": 0, "learned-pencil": 0}


def get_style(name: str) -> Style:
    """The preset called ``name``; a clear ValueError lists the valid names."""
    try:
        return STYLES[name]
    except (KeyError, TypeError):
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))}, got {name!r}"
                         f"{did_you_mean(name, STYLES)}") from None


def closest(name, choices) -> str | None:
    """The choice closest to a misspelt ``name`` (difflib), or None when none is close."""
    import difflib

    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.6)
    return close[0] if close else None


def did_you_mean(name, choices) -> str:
    """`` (did you mean 'ink'?)`` for the choice closest to a misspelt ``name``, else ``""``."""
    match = closest(name, choices)
    return f" (did you mean {match!r}?)" if match else ""


def default_style() -> str:
    """The style ``sketchify photo.jpg``, :func:`sketchify.sketch` and the web page use when
    none is given: ``learned`` where it runs (ONNX Runtime with the network's shipped export,
    which the core install has, or PyTorch: :func:`gan.backend_of`), else ``ink``.

    The measurement behind it (docs/results.md, "Portraits"): since the line head and the faces
    step (2026-12-19) the ``learned`` drawing beats ``ink`` both on the BSDS500 val drawings
    (drawing F 0.69 against 0.49) and on the edge F against the artists' lines of the
    held-apart faces of all three CUFS subsets, at full and at half size; the default follows
    the numbers only where a style wins both.
    """
    import gan

    return "ink" if gan.runtime_problem() else "learned"



def _params_doc() -> str:
    lines = ["", "Parameters of each style (default, accepted range; ``--set KEY=VALUE`` / keyword overrides):", ""]
    for st in STYLES.values():
        lines.append(f"``{st.name}``:")
        lines.extend(f"    {line}" for line in st.describe_params())
    return "\n".join(lines) + "\n"


__doc__ = (__doc__ or "") + "\n" + _params_doc()


def parse_overrides(items) -> dict:
    """``["KEY=VALUE", ...]`` (the CLI's ``--set``) -> style parameters: values parsed as JSON
    (numbers, lists, true/false/null), anything else kept as a string; ``-`` in keys becomes
    ``_``. Raises ValueError for an item without ``=`` or a key.

    Example:
        >>> parse_overrides(["line_low=0.2", "nms=gradient"])
        {'line_low': 0.2, 'nms': 'gradient'}
    """
    import json

    out = {}
    for kv in items:
        key, sep, val = kv.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects KEY=VALUE, got {kv!r}")
        try:
            value = json.loads(val.strip())
        except json.JSONDecodeError:
            value = val.strip()
        out[key.strip().replace("-", "_")] = value
    return out
