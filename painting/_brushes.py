"""Brush schedules and the settings of a painting run (no torch needed to check them).

A *brush* is the abstraction schedule of Im2Painting: how often the guidance L1 looks at the
intermediate canvases, which shape penalties hold the strokes short or thin, and how much
noise shakes the control points while optimising.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import InitVar, dataclass

__all__ = ["Brush", "BRUSHES", "PAINT_STYLES", "PaintParams", "LR_SCHEDULES", "guidance_every", "check_render_size",
           "MAX_RENDER_SIDE", "MAX_RENDER_PIXELS", "MAX_FRAME_PIXELS", "MAX_STEPS"]

#: longest side of a rendered painting, pixels
MAX_RENDER_SIDE = 16384
#: most pixels of one rendered painting (width x height): 2**24, 16.8 Mpx (4096 x 4096; 0.2 GB
#: as float32 RGB, about half a minute on one CPU core)
MAX_RENDER_PIXELS = 2**24
#: most pixels of all the frames of a painting-process animation together (2**25)
MAX_FRAME_PIXELS = 2**25
#: most steps of a run
MAX_STEPS = 100_000


@dataclass(frozen=True)
class Brush:
    """One brush schedule.

    Attributes:
        guidance: the guidance L1 looks at every k-th intermediate canvas, k = ``guidance`` x T
            (rounded, at least 1); None: the last canvas only.
        shapes: shape penalties ``max(0, S - T_s)`` summed over strokes: ``"length"`` (the
            control polygon's length) and/or ``"radius"`` (the centre radius).
        noise: standard deviation (canvas fractions, the paper's beta) of the Gaussian noise
            added to the control points while optimising (never when rendering).
    """

    guidance: float | None
    shapes: tuple[str, ...] = ()
    noise: float = 0.0


#: name -> :class:`Brush`: the seven abstraction schedules of Im2Painting
BRUSHES = {
    "smooth": Brush(guidance=1 / 300),
    "medium": Brush(guidance=1 / 50),
    "coarse": Brush(guidance=None),
    "short": Brush(guidance=1 / 50, shapes=("length",)),
    "thin": Brush(guidance=1 / 50, shapes=("radius",)),
    "short-thin": Brush(guidance=1 / 50, shapes=("length", "radius")),
    "noisy": Brush(guidance=1 / 50, noise=0.05),
}
#: the old name of :data:`BRUSHES` (kept for callers that still use it)
PAINT_STYLES = BRUSHES


def _int(value, name, lo, hi):
    from sketchcore.checks import check_int

    return check_int(value, name, lo, hi)


def guidance_every(brush: str, strokes: int) -> int:
    """The k of "guidance on every k-th intermediate canvas" for a brush and stroke count."""
    frac = BRUSHES[brush].guidance
    return int(strokes) if frac is None else max(1, round(frac * int(strokes)))


#: learning-rate schedules of a painting run: constant, or cosine from ``lr`` to 5% of it
LR_SCHEDULES = ("constant", "cosine")


@dataclass(frozen=True)
class PaintParams:
    """Direct optimisation settings (defaults follow the paper where it says, see
    :mod:`painting`).

    ``brush`` names a schedule of :data:`BRUSHES`; ``size`` is the longer side of the
    optimisation canvas (the paper: 128); ``steps`` Adam steps at ``lr`` on the stroke
    parameters' logits; ``length_limit``/``radius_limit`` are T_s of the shape penalties.
    ``style=`` is the deprecated name of ``brush=`` (a DeprecationWarning).

    Stroke relocation (our addition, not in the paper; ``relocate_every=0`` turns it off):
    every ``relocate_every`` steps during the first 80% of the run, strokes whose visible area
    on the final canvas is below ``relocate_min`` of the canvas (hidden by later strokes, or
    shrunk to nothing) are re-seeded where the painting's error is largest, as small strokes
    with the photo's colour there, and moved to the end of the stroke order.

    Ranges (checked on construction, a ValueError names the field): ``strokes`` integer in
    [1, 10000], ``size`` integer in [16, 1024], ``steps`` integer in [0, 100000],
    ``relocate_every`` integer in [0, 100000], ``seed`` integer in [0, 2**63 - 1], ``lr`` in
    (0, 10], ``lam_perc``, ``lam_guide``, ``lam_shape`` in [0, 1e6], ``length_limit`` in
    [0, 10], ``radius_limit``, ``init_std`` and ``relocate_min`` in [0, 1]; ``lr_schedule``
    one of :data:`LR_SCHEDULES` (``cosine``: from ``lr`` down to 5% of it at the last step);
    ``coarse_fraction`` in [0, 1).

    Coarse to fine (``coarse_fraction`` > 0): that fraction of the steps runs on the photo at
    half of ``size`` (a quarter of the pixels, so those steps cost about a quarter), the rest at
    ``size``. The 13 parameters are fractions of the canvas, so the strokes carry over unchanged,
    with their Adam moments."""

    strokes: int = 300
    brush: str = "medium"
    size: int = 128
    steps: int = 300
    lr: float = 0.05
    lam_perc: float = 1.0
    lam_guide: float = 1.0
    lam_shape: float = 1.0
    length_limit: float = 0.3
    radius_limit: float = 0.05
    init_std: float = 0.1
    seed: int = 0
    relocate_every: int = 25
    relocate_min: float = 0.001
    lr_schedule: str = "constant"
    coarse_fraction: float = 0.0
    style: InitVar[str | None] = None

    def __post_init__(self, style):
        from sketchcore.checks import check_in, check_range, check_seed

        if style is not None:
            warnings.warn("PaintParams(style=...) is deprecated; use brush=...", DeprecationWarning,
                          stacklevel=3)
            check_in(style, "style", tuple(BRUSHES))
            object.__setattr__(self, "brush", style)
        check_in(self.brush, "brush", tuple(BRUSHES))
        check_in(self.lr_schedule, "lr_schedule", LR_SCHEDULES)
        _int(self.strokes, "strokes", 1, 10000)
        _int(self.size, "size", 16, 1024)
        _int(self.steps, "steps", 0, MAX_STEPS)
        _int(self.relocate_every, "relocate_every", 0, MAX_STEPS)
        check_seed(self.seed, "seed", allow_generator=False)
        check_range(self.lr, "lr", 0.0, 10.0, lo_open=True)
        for k in ("lam_perc", "lam_guide", "lam_shape"):
            check_range(getattr(self, k), k, 0.0, 1e6)
        check_range(self.length_limit, "length_limit", 0.0, 10.0)
        for k in ("radius_limit", "init_std", "relocate_min"):
            check_range(getattr(self, k), k, 0.0, 1.0)
        check_range(self.coarse_fraction, "coarse_fraction", 0.0, 1.0, hi_open=True)

    def replace(self, **changes) -> "PaintParams":
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


def check_render_size(width=None, height=None, *, aspect: float | None = None) -> tuple:
    """Check a requested render size before any work: ``width``/``height`` None or integers
    in [1, MAX_RENDER_SIDE] (16384), and (with the other side from ``aspect`` = height / width
    where only one is given) at most MAX_RENDER_PIXELS (2**24) pixels in all. Returns
    ``(width, height)`` as given; a ValueError names the parameter, range and value."""
    if width is not None:
        width = _int(width, "width", 1, MAX_RENDER_SIDE)
    if height is not None:
        height = _int(height, "height", 1, MAX_RENDER_SIDE)
    w, h = width, height
    if aspect is not None and (w is None) != (h is None):
        if w is None:
            w = max(1, round(h / aspect))
        else:
            h = max(1, round(w * aspect))
        if max(w, h) > MAX_RENDER_SIDE:
            name, v = ("width", width) if width is not None else ("height", height)
            raise ValueError(f"{name} = {v} makes a {w} x {h} px painting; its longer side must be "
                             f"at most {MAX_RENDER_SIDE} px")
    if w is not None and h is not None and w * h > MAX_RENDER_PIXELS:
        name, v = ("width", width) if width is not None else ("height", height)
        raise ValueError(f"{name} = {v} makes a {w} x {h} px painting ({w * h} px); at most "
                         f"{MAX_RENDER_PIXELS} px (e.g. 4096 x 4096) are allowed")
    return width, height
