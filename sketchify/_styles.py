"""Named sketch styles: documented parameter sets over the Stage A filters."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import filters

__all__ = ["Style", "STYLES", "get_style"]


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
    ]
}


def get_style(name: str) -> Style:
    """The preset called ``name``; a clear ValueError lists the valid names."""
    try:
        return STYLES[name]
    except KeyError:
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))}, got {name!r}") from None
