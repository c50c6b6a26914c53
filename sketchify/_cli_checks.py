"""The option checks the commands share (private to the command line), all before any work:
the ``--set`` overrides and the checkpoints they name, ``--max-side`` / ``--max-pixels``, the
vector options and ``--layers``; and the records the vector options make (a
:class:`sketchify.TraceOptions` and a :class:`sketchify.PaperOptions`, as the API takes them).
Each raises :class:`sketchify.cli_tools.UsageError` naming the flag."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ._cli_run import torch_missing
from ._styles import parse_overrides
from .cli_tools import MAX_SIDE_LIMIT, UsageError, check_number

if TYPE_CHECKING:
    from ._options import PaperOptions, TraceOptions

__all__ = ["set_overrides", "check_model_overrides", "check_common", "trace_options", "paper_options",
           "check_vector_args", "check_hatching_layer", "style_args", "wants_svg"]


def set_overrides(items) -> dict:
    try:
        return parse_overrides(items)
    except ValueError as e:
        raise UsageError(str(e)) from None


def check_model_overrides(style: str, overrides: dict) -> None:
    """A checkpoint named with ``--set model=PATH`` / ``--set edges=PATH`` is checked (a readable
    file of the right kind) whether or not the style's other settings would load it."""
    from ._styles import STYLES, check_model_path

    st = STYLES.get(style)
    if st is None:
        return
    for key, value in overrides.items():
        rng = st.ranges.get(key)
        if rng is None or rng.kind != "model" or value is None:
            continue
        if isinstance(value, str) and not value.strip():
            raise UsageError(f"--set {key}= is empty; give the path of a checkpoint file (leave the option out "
                             "for the shipped model)")
        try:
            check_model_path(key, value)
        except ValueError as e:
            raise UsageError(f"--set {e}") from None
        import gan

        if key != "edges" and torch_missing():
            continue  # the style's own check says torch is needed
        try:
            if key == "edges":
                gan.cached_runtime(value)
            else:
                gan.cached_translator(value)
        except (gan.CheckpointError, ValueError, OSError, RuntimeError) as e:
            raise UsageError(f"--set {key}={str(value)!r}: {e}") from None


def check_common(a) -> None:
    """--max-side / --max-pixels of any command."""
    if getattr(a, "max_side", None) is not None:
        check_number("--max-side", a.max_side, lo=1, hi=MAX_SIDE_LIMIT, integer=True)
    if getattr(a, "max_pixels", None) is not None:
        check_number("--max-pixels", a.max_pixels, lo=1, integer=True)


def trace_options(a, **change) -> "TraceOptions":
    """The tracing options of the command line (one record, as the API and the batch take it)."""
    from ._options import TraceOptions

    kw = dict(detail=a.detail, min_length=a.min_length, tolerance=a.tolerance, lam_len=a.lam_len,
              lam_curv=a.lam_curv, lam_count=a.lam_count, refine_steps=a.refine_steps, hatching=a.hatching,
              hatch_spacing=a.hatch_spacing, hatch_direction=a.hatch_direction,
              tone_as=getattr(a, "tone", "hatch"))
    return TraceOptions(**{**kw, **change})


def paper_options(a) -> "PaperOptions":
    """The paper and pen of the command line (the SVG's layout; the hatching is spaced for the
    pen in pen mode)."""
    from ._options import PaperOptions

    return PaperOptions(paper=a.paper, margin_mm=a.margin_mm, pen_width_mm=a.pen_width,
                        stroke_width=a.stroke_width, width_mode=a.width_mode, layers=a.layers,
                        ink=getattr(a, "ink", None))


def check_vector_args(a) -> None:
    if a.paper is not None:  # vectorize is imported only where needed: a raster run never loads it
        from vectorize import PAPER_SIZES_MM

        if a.paper.lower() not in PAPER_SIZES_MM:
            raise UsageError(f"--paper must be one of {', '.join(PAPER_SIZES_MM)}, got {a.paper!r}")
    check_number("--min-length", a.min_length, lo=0, hi=10000)
    check_number("--tolerance", a.tolerance, lo=0, hi=100, lo_open=True)
    for flag in ("lam_len", "lam_curv", "lam_count"):
        check_number("--" + flag.replace("_", "-"), getattr(a, flag), lo=0, hi=1000)
    check_number("--refine-steps", a.refine_steps, lo=0, hi=1000, integer=True)
    check_number("--margin-mm", a.margin_mm, lo=0, hi=100)
    check_number("--stroke-width", a.stroke_width, lo=0, hi=1000, lo_open=True)
    check_number("--pen-width", a.pen_width, lo=0, hi=20, lo_open=True)
    check_number("--hatch-spacing", a.hatch_spacing, lo=0.5, hi=1000)
    if a.pen_width is not None and a.stroke_width is not None:
        raise UsageError("give --pen-width (mm, one pen) or --stroke-width (px), not both")
    if a.width_mode == "variable" and a.pen_width is not None:
        raise UsageError("--pen-width needs --width-mode pen")
    if a.width_mode == "pen" and a.stroke_width is not None:
        raise UsageError("--stroke-width needs --width-mode variable (use --pen-width MM for a pen)")
    if a.layers is not None:
        from vectorize import parse_layers

        try:
            got = parse_layers(a.layers)
        except ValueError as e:
            raise UsageError(f"--layers: {e}") from None
        if isinstance(got, tuple) and not got or not (got is None or isinstance(got, (str, tuple))):
            raise UsageError(f"--layers names no layer, got {a.layers!r}: give 'all', 'one', or names among "
                             "outlines, detail, hatching, comma-separated")


#: the layer id of hatching strokes (vectorize's LAYER_NAMES)
HATCHING_LAYER = 3


def check_hatching_layer(a, style: str | None) -> None:
    """``--layers`` that names hatching, for a drawing that has none (a line style, or
    ``--hatching off``; ``trace`` without ``--hatching on``), is refused: the SVG would hold
    nothing (or not what was asked for) without a word."""
    if a.layers is None:
        return
    from vectorize import parse_layers

    got = parse_layers(a.layers)
    if not isinstance(got, tuple) or HATCHING_LAYER not in got or a.layers.strip().lower() == "all":
        return
    if style is None:  # trace
        if a.hatching == "on":
            return
        raise UsageError(f"--layers {a.layers}: a traced drawing has no hatching layer without --hatching on "
                         "(its filled areas become hatching)")
    from ._vector import HATCH_STYLES

    if a.hatching == "on" or (a.hatching == "auto" and style in HATCH_STYLES):
        return
    why = "with --hatching off" if a.hatching == "off" else "(a line style)"
    raise UsageError(f"--layers {a.layers}: style {style!r} draws no hatching {why}; hatching comes with "
                     f"{', '.join(HATCH_STYLES)} (or --hatching on); drop hatching from --layers or pick "
                     "such a style")


def style_args(a) -> dict:
    """The default style when none is given, the --set overrides, and every size and vector
    option checked: what sketch and batch check before any work."""
    if a.style is None:
        from ._styles import default_style

        a.style = default_style()
    overrides = set_overrides(a.overrides)
    check_common(a)
    check_vector_args(a)
    if (a.svg if hasattr(a, "svg") else wants_svg(a)):  # batch --svg, or an SVG sketch
        check_hatching_layer(a, a.style)
    check_model_overrides(a.style, overrides)
    return overrides


def wants_svg(a) -> bool:
    """Whether a sketch command writes SVG (an .svg output, or --format svg into a folder)."""
    return Path(a.output).suffix.lower() == ".svg" or getattr(a, "format", None) == "svg"
