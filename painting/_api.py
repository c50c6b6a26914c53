"""A photo (array) into a :class:`Painting`, and a painting into PNG/JPEG/SVG/GIF files."""

from __future__ import annotations

import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = ["Painting", "paint", "save_painting"]


class Painting(NamedTuple):
    """Result of :func:`paint`: the strokes (pixels of the optimisation canvas, ``meta`` has
    its width/height) and ``info`` (loss history, final L1, time)."""

    strokes: object
    info: dict

    def render(self, width: int | None = None, height: int | None = None, **kw):
        from ._render import render_painting

        return render_painting(self.strokes, width, height, **kw)

    def svg(self, width: int | None = None) -> str:
        from ._render import painting_svg

        return painting_svg(self.strokes, width)


def paint(image: np.ndarray, params, *, perceptual=None, init=None, progress: bool = False,
          backend: str = "auto", colours: str = "given", estimate=None) -> Painting:
    """Paint a float32 RGB photo (H, W, 3) in [0, 1] with the settings ``params``
    (:class:`painting.PaintParams`); ``perceptual(pred, target)`` an optional extra loss,
    ``init`` (T, 13) optional initial strokes (a painter network's: then ``params.steps`` is
    the fine-tune; ``colours="solve"`` gives them their least-squares colours first). See
    :func:`painting.paint_optimize` (``estimate``: its early guess of the seconds);
    ``info["seconds"]`` is the time."""
    from ._optimize import paint_optimize

    t0 = time.perf_counter()
    s, info = paint_optimize(image, params, perceptual=perceptual, init=init, progress=progress,
                             backend=backend, colours=colours, estimate=estimate)
    info["seconds"] = time.perf_counter() - t0
    info.pop("params", None)
    return Painting(s, info)


def save_painting(path, painting: Painting, *, width: int | None = None, protect=(),
                  animation=None, frames_every: int = 10, texture=None, texture_strength: float = 1.0) -> Path:
    """Write a painting as PNG/JPEG (rendered at ``width``) or SVG (by extension), atomically;
    ``animation`` (a .gif path) also writes the painting process, a frame every
    ``frames_every`` strokes. ``width``: None (512) or an integer in [1, 16384], at most
    2**24 px with the painting's aspect (checked before anything is rendered). ``texture``
    (raster only; see :func:`painting.render_painting`): SVG keeps flat strokes."""
    from sketchcore.io import atomic_write_bytes, save_image

    from ._brushes import check_render_size
    from ._render import animation_gif

    check_render_size(width)
    p = Path(path)
    w = width or 512
    # one render gives both the image and the animation's frames
    svg = p.suffix.lower() == ".svg"
    tex = dict(texture=None if svg else texture, texture_strength=texture_strength)
    img, frames = painting.render(w, frames_every=frames_every, **tex) if animation is not None else (None, None)
    if svg:
        atomic_write_bytes(p, painting.svg(w).encode(), protect=protect)
    else:
        save_image(p, painting.render(w, **tex) if img is None else img, protect=protect)
    if animation is not None:
        atomic_write_bytes(animation, animation_gif(frames), protect=protect)
    return p
