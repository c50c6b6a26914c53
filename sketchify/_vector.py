"""Public vector API: photo or line drawing -> strokes -> SVG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._api import sketch
from ._options import HATCHING_MODES, PaperOptions, TraceOptions

__all__ = ["vectorize", "trace", "save_svg", "HATCH_STYLES", "HATCHING_MODES", "style_parts", "prepare_image",
           "hatch_tone"]

#: styles whose vector form draws their tone (or fills) as hatching by default
HATCH_STYLES = ("pencil", "shaded", "learned-pencil", "xdog")
#: filled areas wider than this (px) become hatching in the fill split (xdog, trace)
FILL_RADIUS = 2


def _check_hatch(hatching, hatch_spacing, hatch_direction, tone_as="hatch"):
    """trace()'s hatching options, checked by the one record that checks them (:class:`TraceOptions`)."""
    TraceOptions(hatching=hatching, hatch_spacing=hatch_spacing, hatch_direction=hatch_direction,
                 tone_as=tone_as)


#: a filled area smaller than this many hatch spacings squared stays a stroke: hatched, it was
#: an "asterisk" of crossing lines (2026-12-20)
MIN_FILL_SPACINGS = 3.0


def _default_hatch_spacing(shape) -> float:
    """The densest hatching spacing (px) when none is given: the longer side / 200, >= 2 px."""
    return max(2.0, round(max(shape[:2]) / 200, 1))


def _fill_split(ink: np.ndarray, radius: int = FILL_RADIUS):
    """(lines, fill): the filled areas (wider than ``2 radius + 1`` px, and larger than
    :data:`MIN_FILL_SPACINGS` default hatch spacings squared) of an ink map apart from its
    lines, so that fills become hatching and lines, dots and small fills stay strokes."""
    import cv2

    solid = (ink > 0.5).astype(np.uint8)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    fill = cv2.morphologyEx(solid, cv2.MORPH_OPEN, k)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(fill, connectivity=8)
    small = stats[:, cv2.CC_STAT_AREA] < (MIN_FILL_SPACINGS * _default_hatch_spacing(ink.shape)) ** 2
    small[0] = True  # the background
    fill = ~small[labels]
    lines = np.where(fill, 0.0, ink).astype(np.float32)
    tone = np.where(fill, ink, 0.0).astype(np.float32)
    return lines, tone


def _prepare(image, style, max_side, overrides):
    """The photo as sketch() sees it (:func:`sketchcore.prepare_image`) and the style's checked params."""
    from sketchcore.photo import prepare_image

    from ._styles import get_style

    st = get_style(style)
    params = st.check(overrides)
    return prepare_image(image, max_side=max_side, stage=st.name).image, params


def _style_parts(image, style, params):
    """(ink, lines, tone) of a tone style: the style's own ink map (as :func:`sketch` gives
    it), the line part to trace and the tone part to hatch (ink in [0, 1])."""
    import filters

    if style == "pencil":
        ink, lines, tone = filters.pencil(image, **params, return_parts=True)
        import cv2

        tone = cv2.GaussianBlur(np.asarray(tone, np.float32), (0, 0), 1.5)  # the paper grain off
    elif style == "shaded":
        p = dict(params)
        levels, weight, gamma = p.pop("tone_levels"), p.pop("tone_weight"), p.pop("tone_gamma")
        lines = filters.fdog(image, **p)
        tone = weight * filters.tone_map(image, levels=levels, gamma=gamma)
        ink = 1.0 - (1.0 - lines) * (1.0 - tone)
    elif style == "learned-pencil":
        from ._learned import learned_parts

        # the raster's own parts: the same tone (the network's tone head, or model=PATH's) as
        # sketch() draws, not a second network's
        lines, tone = learned_parts(image, **params)
        tone = params["tone_weight"] * tone if tone is not None else np.zeros_like(lines)
        ink = 1.0 - (1.0 - params.get("line_weight", 1.0) * lines) * (1.0 - tone)  # lines traced at full ink
    else:  # xdog and any other: the fills are the tone
        from ._styles import get_style

        ink = get_style(style).render(image, **params)
        ink = np.clip(ink, 0, 1)
        lines, tone = _fill_split(ink)
    c = lambda a: np.clip(np.asarray(a, np.float32), 0, 1)  # noqa: E731
    return c(ink), c(lines), c(tone)


#: the shortest hatching line, in densest spacings (2026-12-20: shorter runs were the stray
#: ticks of the crosshatching)
MIN_HATCH_SPACINGS = 2.0


#: the hatching keeps this many densest spacings clear of the drawn lines (an illustrator's halo:
#: the lines read above the tone, a face's features above its hatching; 1 px before 2026-12-25)
HALO_SPACINGS = 1.0


def _outside_lines(lines, gap: int = 1):
    """Where the tone's strokes may go: away from the drawn lines (``lines > 0.5``, grown by
    ``gap`` px), so that no hatching line crosses an outline; None when there are no lines."""
    if lines is None:
        return None
    import cv2

    drawn = (np.asarray(lines) > 0.5).astype(np.uint8)
    if not drawn.any():
        return None
    if gap > 0:
        drawn = cv2.dilate(drawn, np.ones((2 * gap + 1, 2 * gap + 1), np.uint8))
    return drawn == 0


def _hatch(tone, image, *, spacing, direction, pen=None, kind="hatch", lines=None):
    """The strokes of ``tone``: hatching every ``spacing`` px at the densest, or (``pen``: the
    pen width in source px, and no ``spacing``) spaced so that the pen's ink covers the paper
    like the tone; ``kind`` ``"stipple"`` / ``"single-line"``: stipples (or one line through
    them) about ``spacing`` px apart at the darkest (default: the longer side / 150, >= 3 px).
    With ``lines`` (the drawing's line map), hatching stops at the lines: none crosses one."""
    import vectorize

    if spacing is None and pen is None:
        spacing = (max(3.0, round(max(tone.shape) / 150, 1)) if kind != "hatch"
                   else _default_hatch_spacing(tone.shape))
    kw = dict(pen=float(pen)) if spacing is None else dict(spacing=float(spacing))
    if kind != "hatch":
        return vectorize.stipple(tone, tsp=kind == "single-line", **kw)
    families = 2 if direction == "flow" else len(vectorize.HATCH_ANGLES)
    densest = float(spacing) if spacing is not None else vectorize.pen_spacing(float(pen), families)
    # no hatching line shorter than MIN_HATCH_SPACINGS spacings: no stray ticks
    min_length = MIN_HATCH_SPACINGS * densest
    region = _outside_lines(lines, max(1, round(HALO_SPACINGS * densest)))
    if direction == "flow":  # continuous streamlines along the photo's flow (no tiles)
        from filters import structure_tensor_flow

        flow = structure_tensor_flow(image if image is not None else 1.0 - tone, tensor_sigma=3.0)[0]
        return vectorize.streamline_hatch(tone, flow, region=region,
                                          min_length=max(6.0, min_length), **kw)
    return vectorize.hatch(tone, region=region, min_length=max(3.0, min_length), **kw)


def _fit_params(tolerance, lam_len, lam_curv, lam_count, detail):
    from vectorize import detail_params

    return detail_params(detail, tolerance=tolerance, lam_len=lam_len, lam_curv=lam_curv,
                         lam_count=lam_count)


def trace(drawing, *, detail: str = "medium", min_length: float | None = None,
          threshold="otsu", tolerance: float | None = None, lam_len: float | None = None,
          lam_curv: float | None = None, lam_count: float | None = None,
          refine_steps: int = 0, max_side: int | None = None, hatching: str = "auto",
          hatch_spacing: float | None = None, hatch_direction: str = "fixed", tone_as: str = "hatch"):
    """Vectorize an existing line drawing (dark lines on light paper: a scan, a sketch).

    Args:
        drawing: a path or a float array (H, W) / (H, W, 3) in [0, 1] (paper = 1).
        detail, min_length, threshold, refine_steps: see :func:`vectorize.vectorize_ink`.
        tolerance, lam_len, lam_curv, lam_count: fitting weights (:class:`vectorize.FitParams`).
        hatching: ``"on"`` hatches the drawing's filled areas (wider than 5 px) instead of
            tracing them as wide strokes; ``"auto"`` and ``"off"`` trace everything.
        hatch_spacing, hatch_direction, tone_as: see :func:`vectorize` (this module).

    Returns:
        (strokes, ink): the :class:`vectorize.StrokeSet` and the ink map it came from.

    Raises:
        MemoryLimitError: the tracing's estimated memory (``MEMORY_MODEL["trace"]``, after
            ``max_side``) is more than the machine can give (from a file's header, before
            decoding).
    """
    from sketchcore.photo import prepare_image
    from vectorize import vectorize_ink

    _check_hatch(hatching, hatch_spacing, hatch_direction, tone_as)
    # the decode and the tracing's memory checked from a file's header, again at the working size
    img, path = prepare_image(drawing, max_side=max_side, stage="trace", mode="gray", name="drawing")
    ink = np.clip(1.0 - img, 0, 1).astype(np.float32)
    fit = _fit_params(tolerance, lam_len, lam_curv, lam_count, detail)
    lines, tone = _fill_split(ink) if hatching == "on" else (ink, None)
    strokes = vectorize_ink(lines, detail=detail, min_length=min_length, threshold=threshold, fit=fit,
                            refine_steps=refine_steps)
    if tone is not None:
        strokes = _with_hatching(strokes, _hatch(tone, None, spacing=hatch_spacing, direction=hatch_direction,
                                                 kind=tone_as, lines=lines))
    return strokes, ink


def _with_hatching(strokes, hatching):
    from vectorize import StrokeSet

    meta = dict(strokes.meta)
    out = StrokeSet.concat([strokes, hatching])
    out.meta.update(meta, hatching_strokes=len(hatching))
    return out


def _read_options(options, paper, overrides):
    """(TraceOptions, PaperOptions, style parameters) of a :func:`vectorize` call (the keyword
    forms folded into the records; a setting given both ways is refused)."""
    picked, rest = TraceOptions.split(overrides)
    named = [k for k in TraceOptions.fields() if k in overrides]
    if options is None:
        options = picked
    elif named:
        raise ValueError(f"give the tracing options either in options= or as keywords, not both: {named}")
    elif not isinstance(options, TraceOptions):
        raise TypeError(f"options must be a sketchify.TraceOptions, got {type(options).__name__}")
    paper_kw = {k: rest.pop(k) for k in ("margin_mm", "pen_width_mm") if k in rest}
    if paper is None or isinstance(paper, str):
        paper = PaperOptions(paper=paper, **paper_kw)
    elif not isinstance(paper, PaperOptions):
        raise TypeError(f"paper must be a paper name or a sketchify.PaperOptions, got {type(paper).__name__}")
    elif paper_kw:
        raise ValueError(f"give margin_mm / pen_width_mm in paper=PaperOptions(...), not both: {list(paper_kw)}")
    return options, paper, rest


def vectorize(image, *, style: str | None = None, options: TraceOptions | None = None,
              paper: PaperOptions | str | None = None, params: dict | None = None,
              max_side: int | None = None, **overrides):
    """Photo -> line drawing (``style``) -> strokes.

    Three kinds of settings, each in its own place (:mod:`sketchify._options`):

    * ``params``: the style's parameters (as ``sketch(image, style=..., **params)`` takes them);
    * ``options``: a :class:`TraceOptions`, how the drawing is traced and hatched;
    * ``paper``: a :class:`PaperOptions` (or a paper name), the paper and pen the SVG is for;
      without an explicit ``hatch_spacing`` the hatching is spaced from the pen width on that
      paper (:func:`vectorize.pen_px`), so that its ink covers the paper like the tone
      (docs/plotter.md: tone error 0.028 against 0.049 with the pixel spacing).

    Keyword calls keep working: a keyword that is a :class:`TraceOptions` field (``detail=``,
    ``min_length=``, ``hatching=``, ...) is a tracing option, ``margin_mm=`` /
    ``pen_width_mm=`` are paper options, any other keyword is a style parameter. The
    ``learned`` styles' ``min_length`` (the shortest drawn line) therefore goes in ``params``,
    the tracer's in ``options``: different settings.

    ``refine_steps=None`` takes the style's default (:data:`sketchify.DEFAULT_REFINE_STEPS`:
    0 for every style today; refinement against the drawing through the soft rasterizer is
    there on request).

    Tone as hatching (``hatching="auto"``: on for :data:`HATCH_STYLES`, ``pencil``, ``shaded``,
    ``learned-pencil`` and ``xdog``): the style's line part is traced into strokes and its tone
    part (the pencil tone, the tone map, the learned tone head, or xdog's filled areas) becomes
    parallel hatching strokes (:func:`vectorize.hatch`, ``layer`` 3): line spacing from the
    darkness, cross-hatching at darker tones, every ``hatch_spacing`` px at the densest
    (default: the longer side / 200, at least 2 px), at fixed angles or, with
    ``hatch_direction="flow"``, along the edge tangent flow. ``"off"`` traces the whole ink map
    as before; ``"on"`` also splits the fills of a line style.

    Returns:
        (strokes, ink): the :class:`vectorize.StrokeSet` in pixels and the ink map.

    Raises:
        MemoryLimitError: the style's or the tracing's estimated memory at the working size is
            more than the machine can give (checked before each stage).

    Example:
        >>> from skimage import data
        >>> import sketchify
        >>> strokes, ink = sketchify.vectorize(data.astronaut()[::4, ::4] / 255.0)
        >>> len(strokes) > 10
        True
    """
    from vectorize import vectorize_ink

    from ._api import check_style_memory
    from ._styles import DEFAULT_REFINE_STEPS

    if style is None:
        from ._styles import default_style

        style = default_style()
    opts, paper, overrides = _read_options(options, paper, overrides)
    overrides = {**(params or {}), **overrides}
    refine_steps = DEFAULT_REFINE_STEPS.get(style, 0) if opts.refine_steps is None else opts.refine_steps
    fit = _fit_params(opts.tolerance, opts.lam_len, opts.lam_curv, opts.lam_count, opts.detail)
    trace_kw = dict(detail=opts.detail, min_length=opts.min_length, fit=fit, refine_steps=refine_steps)
    path = image if isinstance(image, (str, Path)) else None
    if opts.hatching == "on" or (opts.hatching == "auto" and style in HATCH_STYLES):
        img, params = _prepare(image, style, max_side, overrides)
        ink, lines, tone = _style_parts(img, style, params)
        check_style_memory("trace", lines, path=path)
        strokes = vectorize_ink(lines, **trace_kw)
        pen = None
        if paper.hatches_for_the_pen and opts.hatch_spacing is None:
            from vectorize import DEFAULT_PEN_WIDTH_MM, pen_px

            pen = pen_px(tone.shape[1], tone.shape[0], paper=paper.paper, margin_mm=paper.margin_mm,
                         pen_width_mm=DEFAULT_PEN_WIDTH_MM if paper.pen_width_mm is None else paper.pen_width_mm)
        strokes = _with_hatching(strokes, _hatch(tone, img, spacing=opts.hatch_spacing, lines=lines,
                                                 direction=opts.hatch_direction, pen=pen, kind=opts.tone_as))
    else:
        res = sketch(image, style=style, max_side=max_side, **overrides)
        ink = res.ink
        check_style_memory("trace", ink, path=path)
        strokes = vectorize_ink(ink, **trace_kw)
    strokes.meta["style"] = style
    return strokes, ink


def save_svg(path, strokes, width: int, height: int, *, protect=(), **kw) -> dict:
    """Write strokes as SVG (atomically, through :func:`sketchcore.atomic_write`); refuses to
    overwrite a protected input; a failed write raises :class:`sketchcore.ImageWriteError`."""
    from vectorize import write_svg

    return write_svg(Path(path), strokes, int(width), int(height), protect=protect, **kw)


#: the steps of :func:`vectorize`, public for benchmarks that look inside it
#: (``benchmarks/bench_hatching.py``): the photo prepared for a style, its line and tone parts,
#: and the hatching of a tone map.
prepare_image = _prepare
style_parts = _style_parts
hatch_tone = _hatch
