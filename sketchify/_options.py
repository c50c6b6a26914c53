"""The options of the face, one frozen record per concern, shared by the API, the CLI, the
batch and the web server:

* the style's parameters stay in the :class:`~sketchify.Style` table (``sketch(**params)``,
  ``--set KEY=VALUE``);
* :class:`TraceOptions`: how a drawing becomes strokes (the tracer and the hatching);
* :class:`PaperOptions`: the paper and pen an SVG is laid out for.

Keeping them apart is what lets a style and the tracer both have a ``min_length``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["TraceOptions", "PaperOptions", "DETAIL_LEVELS", "HATCHING_MODES", "HATCH_DIRECTIONS", "TONE_STROKES"]

DETAIL_LEVELS = ("low", "medium", "high")
HATCHING_MODES = ("auto", "on", "off")
HATCH_DIRECTIONS = ("fixed", "flow")
#: a paint or a batch that will take longer than this (seconds) says so, once, as it starts
ESTIMATE_NOTE_SECONDS = 10.0
#: how a tone becomes strokes: hatching, stipples (dots), or one continuous line through them
TONE_STROKES = ("hatch", "stipple", "single-line")


def _number(name, value, lo, hi, *, lo_open=False, integer=False, optional=True, unit=""):
    if value is None and optional:
        return
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and integer:
        ok = float(value).is_integer()
    if ok:
        ok = (lo < value if lo_open else lo <= value) and value <= hi
    if not ok:
        kind = ("an integer" if integer else "a number") + (f" of {unit}" if unit else "")
        raise ValueError(f"{name} must be {kind} in {'(' if lo_open else '['}{lo}, {hi}], got {value!r}")


def _option(name, value, options, *, optional=False):
    if value is None and optional:
        return
    if value not in options:
        listed = ", ".join(map(repr, options[:-1])) + f" or {options[-1]!r}"
        raise ValueError(f"{name} must be {listed}, got {value!r}")


@dataclass(frozen=True)
class TraceOptions:
    """How a drawing becomes strokes: the tracer's options (apart from the style's parameters).

    Attributes:
        detail: ``"low"``, ``"medium"`` or ``"high"``: the fitting presets
            (:func:`vectorize.detail_params`).
        min_length: the shortest traced stroke in px (None: the preset's).
        tolerance, lam_len, lam_curv, lam_count: the fitting weights
            (:class:`vectorize.FitParams`; None: the preset's).
        refine_steps: gradient refinement steps against the drawing (None: the style's default,
            :data:`sketchify.DEFAULT_REFINE_STEPS`).
        hatching: ``"auto"`` (the tone styles hatch their tone), ``"on"``, ``"off"``.
        hatch_spacing: px between hatching lines at the densest (None: from the size, or from
            the pen on the paper).
        hatch_direction: ``"fixed"`` angles or ``"flow"`` (continuous streamlines along the
            photo's flow, evenly spaced by the tone: :func:`vectorize.streamline_hatch`).
        tone_as: how the tone is drawn: ``"hatch"`` (hatching), ``"stipple"`` (weighted Voronoi
            stippling, :func:`vectorize.stipple`) or ``"single-line"`` (one continuous path
            through the stipples, TSP-ordered).
    """

    detail: str = "medium"
    min_length: float | None = None
    tolerance: float | None = None
    lam_len: float | None = None
    lam_curv: float | None = None
    lam_count: float | None = None
    refine_steps: int | None = None
    hatching: str = "auto"
    hatch_spacing: float | None = None
    hatch_direction: str = "fixed"
    tone_as: str = "hatch"

    def __post_init__(self):
        _option("detail", self.detail, DETAIL_LEVELS)
        _number("min_length", self.min_length, 0, 10000)
        _number("tolerance", self.tolerance, 0, 100, lo_open=True)
        for k in ("lam_len", "lam_curv", "lam_count"):
            _number(k, getattr(self, k), 0, 1000)
        _number("refine_steps", self.refine_steps, 0, 1000, integer=True)
        _option("hatching", self.hatching, HATCHING_MODES)
        _number("hatch_spacing", self.hatch_spacing, 0.5, 1000, unit="px")
        _option("hatch_direction", self.hatch_direction, HATCH_DIRECTIONS)
        _option("tone_as", self.tone_as, TONE_STROKES)

    def kwargs(self) -> dict:
        """The options as keywords (of :func:`sketchify.trace`, which takes them one by one)."""
        return dataclasses.asdict(self)

    @classmethod
    def fields(cls) -> tuple:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def split(cls, kwargs: dict) -> tuple["TraceOptions", dict]:
        """(the options named in ``kwargs``, the rest): how keyword calls of
        :func:`sketchify.vectorize` are read."""
        names = cls.fields()
        return cls(**{k: v for k, v in kwargs.items() if k in names}), {k: v for k, v in kwargs.items()
                                                                         if k not in names}


@dataclass(frozen=True)
class PaperOptions:
    """The paper and pen an SVG is laid out for (:func:`vectorize.to_svg`'s layout options);
    the hatching of a tone is spaced for that pen on that paper.

    Attributes:
        paper: ``"a4"``, ``"letter"``, ... (:data:`vectorize.PAPER_SIZES_MM`) or None (pixels).
        margin_mm: the margin on the paper.
        pen_width_mm: the pen's width on the paper (None: 0.3 mm where a paper is given).
        stroke_width: the stroke width in source px (None: the writer's default).
        width_mode: ``"pen"``, ``"variable"`` or ``"fixed"`` (None: ``"pen"`` when
            ``pen_width_mm`` is given, else the writer's default).
        layers: which layers to write: ``"all"``, ``"one"`` or comma-separated names
            (:func:`vectorize.parse_layers`; None: all with a paper, else one).
        ink: ``"black"``, ``"preview"`` (layer colours on screen) or None (the writer's
            default: black with a pen, the strokes' own colours otherwise); ``to_svg``'s ``ink``.
    """

    paper: str | None = None
    margin_mm: float = 10.0
    pen_width_mm: float | None = None
    stroke_width: float | None = None
    width_mode: str | None = None
    layers: str | None = None
    ink: str | None = None

    def __post_init__(self):
        from vectorize import PAPER_SIZES_MM

        if self.paper is not None:
            if not isinstance(self.paper, str) or self.paper.lower() not in PAPER_SIZES_MM:
                raise ValueError(f"paper must be one of {', '.join(PAPER_SIZES_MM)}, got {self.paper!r}")
            object.__setattr__(self, "paper", self.paper.lower())
        _number("margin_mm", self.margin_mm, 0, 100, optional=False)
        _number("pen_width_mm", self.pen_width_mm, 0, 20, lo_open=True)
        _number("stroke_width", self.stroke_width, 0, 1000, lo_open=True)
        from vectorize import WIDTH_MODES

        _option("width_mode", self.width_mode, tuple(WIDTH_MODES), optional=True)
        from vectorize import INK_MODES

        _option("ink", self.ink, tuple(m for m in INK_MODES if m is not None), optional=True)

    def hatch_kwargs(self) -> dict:
        """The paper and pen the hatching is spaced for, as :func:`sketchify.vectorize` keywords
        (empty when :attr:`hatches_for_the_pen` is false)."""
        if not self.hatches_for_the_pen:
            return {}
        return dict(paper=self.paper, margin_mm=self.margin_mm, pen_width_mm=self.pen_width_mm)

    def svg_kwargs(self) -> dict:
        """The keywords of :func:`vectorize.write_svg` / :func:`vectorize.to_svg`."""
        mode = self.width_mode
        if mode is None and self.pen_width_mm is not None:
            mode = "pen"
        return dict(paper=self.paper, margin_mm=self.margin_mm, stroke_width=self.stroke_width,
                    pen_width_mm=self.pen_width_mm, width_mode=mode, layers=self.layers, ink=self.ink)

    @property
    def hatches_for_the_pen(self) -> bool:
        """Whether hatching is spaced for the pen on the paper (a paper, in pen mode; variable
        widths keep the pixel spacing)."""
        return self.paper is not None and self.width_mode != "variable"
