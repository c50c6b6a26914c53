"""Named sketch styles: documented parameter sets over the Stage A filters."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import filters

__all__ = ["Style", "STYLES", "get_style", "DEFAULT_REFINE_STEPS", "default_style"]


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
    """

    name: str
    description: str
    params: dict
    render: Callable[..., np.ndarray] = field(repr=False)
    best_for: str = ""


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


def _nms(strength: np.ndarray) -> np.ndarray:
    """Keep a pixel of a soft edge map only where it is a maximum across the edge (along its
    gradient direction, quantised to 4 directions): crisp one-pixel lines."""
    import cv2

    s = strength.astype(np.float32)
    sm = cv2.GaussianBlur(s, (0, 0), 1.0)
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3)
    ang = (np.rad2deg(np.arctan2(gy, gx)) + 180.0) % 180.0
    p = np.pad(s, 1, mode="edge")
    h, w = s.shape

    def at(dy, dx):
        return p[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]

    keep = np.zeros_like(s, bool)
    for lo, hi, (dy, dx) in ((0, 22.5, (0, 1)), (157.5, 180.1, (0, 1)), (22.5, 67.5, (1, 1)),
                             (67.5, 112.5, (1, 0)), (112.5, 157.5, (1, -1))):
        sel = (ang >= lo) & (ang < hi)
        keep |= sel & (s >= at(dy, dx)) & (s >= at(-dy, -dx))
    return np.where(keep, s, 0.0).astype(np.float32)


def _learned(img, *, model, line_low, line_high, line_width, line_blur, tone_weight):
    """Outline (and tone) of the Stage B translator, drawn as crisp lines: non-maximum
    suppression across the outline, hysteresis between ``line_low`` and ``line_high`` (weak
    pixels kept only where connected to strong ones, as in Canny), ``line_width`` dilations."""
    import cv2
    from skimage.filters import apply_hysteresis_threshold

    try:
        from gan import cached_translator
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ValueError("the 'learned' style needs torch: pip install 'sketchify[torch]'") from e
    from gan._model import CheckpointError

    if not 0 <= line_low < line_high <= 1:
        raise ValueError(f"need 0 <= line_low < line_high <= 1, got {line_low!r}, {line_high!r}")
    if not 0 <= tone_weight <= 1:
        raise ValueError(f"tone_weight must be in [0, 1], got {tone_weight!r}")
    if int(line_width) != line_width or not 0 <= line_width <= 8:
        raise ValueError(f"line_width must be an integer in 0..8, got {line_width!r}")
    try:
        out = cached_translator(model)(img)
    except CheckpointError as e:
        raise ValueError(str(e)) from e
    nms = _nms(out["outline"])
    keep = apply_hysteresis_threshold(nms, line_low, line_high)
    lines = (np.clip((nms - line_low) / (line_high - line_low), 0, 1) * keep).astype(np.float32)
    if line_width > 0:
        lines = cv2.dilate(lines, np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8), iterations=int(line_width))
    if line_blur > 0:
        lines = np.clip(cv2.GaussianBlur(lines, (0, 0), line_blur) * 1.5, 0, 1)
    return 1.0 - (1.0 - lines) * (1.0 - tone_weight * out["tone"])


STYLES: dict[str, Style] = {
    s.name: s
    for s in [
        Style(
            "ink",
            "clean pen lines: flow-based DoG (Kang et al. 2007) along the edge tangent flow",
            dict(sigma_c=1.0, rho=0.995, sigma_m=3.0, tau=0.5, phi=40.0, pre_sigma=0.8,
                 etf_radius=5, etf_iterations=2, threshold="soft"),
            _ink,
            "portraits and objects; the default line extractor, good input for vectorizing",
        ),
        Style(
            "pencil",
            "graphite pencil drawing: directional strokes and textured tone (Lu et al. 2012)",
            dict(kernel_fraction=1 / 30, line_width=1.0, stroke_gamma=1.0,
                 weights=(52.0, 37.0, 11.0), texture_lambda=0.2, texture_angle=50.0, rng=0),
            _pencil,
            "landscapes, buildings and faces when you want shading, not only lines",
        ),
        Style(
            "contour",
            "sparse bold outlines: FDoG at a coarse scale on a smoothed photo, steep threshold",
            dict(sigma_c=1.5, rho=0.985, sigma_m=4.0, tau=0.5, phi=120.0, pre_sigma=2.0,
                 etf_radius=6, etf_iterations=2, threshold="soft"),
            _contour,
            "colouring-book outlines and pen-plotter line art with few strokes",
        ),
        Style(
            "xdog",
            "bold graphic ink with filled darks: XDoG soft thresholding (Winnemöller et al. 2012)",
            dict(sigma=0.9, k=1.6, p=25.0, epsilon=0.35, phi=12.0, threshold="soft"),
            _xdog,
            "high-contrast, comic-like renderings",
        ),
        Style(
            "shaded",
            "ink lines over three soft tone levels (FDoG + guided-filter tone map)",
            dict(sigma_c=1.0, rho=0.995, sigma_m=3.0, tau=0.5, phi=40.0, pre_sigma=0.8,
                 etf_radius=5, etf_iterations=2, threshold="soft", tone_levels=4,
                 tone_weight=0.45, tone_gamma=1.3),
            _shaded,
            "illustrations that need light and shade with clean lines",
        ),
        Style(
            "learned",
            "the Stage B translator (U-Net trained on human boundaries, artist sketches and 3D "
            "renders): the outlines a person would draw, thinned, plus optional learned tone",
            dict(model=None, line_low=0.35, line_high=0.6, line_width=1, line_blur=0.7, tone_weight=0.0),
            _learned,
            "object outlines without texture clutter; photos of scenes and things; vector output",
        ),
        Style(
            "learned-pencil",
            "the translator's outlines over its learned pencil tone (trained on artist sketches)",
            dict(model=None, line_low=0.35, line_high=0.6, line_width=0, line_blur=0.6, tone_weight=0.9),
            _learned,
            "portraits and faces: the closest to an artist's pencil sketch on CUFS (SSIM)",
        ),
    ]
}

#: gradient refinement steps that vector output uses by default, per style (0 = none)
DEFAULT_REFINE_STEPS = {"learned": 30, "learned-pencil": 30}


def get_style(name: str) -> Style:
    """The preset called ``name``; a clear ValueError lists the valid names."""
    try:
        return STYLES[name]
    except KeyError:
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))}, got {name!r}") from None


def default_style() -> str:
    """The style ``sketchify photo.jpg`` uses when none is given.

    ``learned``: on BSDS500 val its outlines score ODS 0.642 against 0.598 for the best
    classical filter (docs/results.md), so it is the default wherever torch and the shipped
    model are installed; without them (the NumPy/OpenCV core install) it is ``ink``.
    """
    try:
        import torch  # noqa: F401

        from gan import DEFAULT_MODEL
    except ImportError:
        return "ink"
    return "learned" if DEFAULT_MODEL.exists() else "ink"

