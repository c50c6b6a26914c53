"""Painting: a photo into a few hundred coloured brush strokes by direct optimisation (after
Im2Painting), in one place.

A painting is T quadratic-Bézier strokes, each with 13 parameters in [0, 1]
(:func:`params_to_strokes`), laid over a white canvas in order through the soft rasterizer's
paint mode (:func:`vectorize.rasterize`), so a painting renders at any size from its
parameters.

Loss: ``lam_perc * L_perc(I, C_T) + lam_guide * mean_t L1(I, C_t)``: the guidance L1 on every
intermediate canvas (brush ``smooth``), every k-th (``medium``, k = T / 50, i.e. 6 for 300
strokes) or only the last (``coarse``); optional shape penalties ``max(0, S - T_s)`` summed
over strokes: control-polygon length with T_s = 0.3 (``short``), centre radius with
T_s = 0.05 (``thin``), or both (``short-thin``); ``noisy`` adds Gaussian noise (beta = 0.05)
to the control points while optimising (not when rendering). ``L_perc`` is any callable (the
VGG16 backend lives in ``gan``); without one, only the L1 terms are used.

Where things are:

* :mod:`painting._brushes` — :class:`Brush` schedules (:data:`BRUSHES`), :class:`PaintParams`,
  render-size bounds (no torch needed);
* :mod:`painting._params` — the 13-parameter layout, grid initialisation, shape penalties;
* :mod:`painting._guidance` — :func:`paint_guidance` (torch) and :func:`painter_loss`, the
  painter network's training loss; :mod:`painting._kernel` — its fused numba kernel;
* :mod:`painting._optimize` — :func:`paint_optimize` (Adam) and stroke relocation;
* :mod:`painting._colours` — :func:`solve_colours`: the least-squares colours of given stroke
  shapes, in closed form (the final canvas is linear in the colours);
* :mod:`painting._render` — :func:`render_painting`, process frames and GIF, :func:`painting_svg`;
* :mod:`painting._api` — :func:`paint` and :func:`save_painting`;
* :mod:`painting._levels` — :func:`paint_levels`: coarse to fine with a painter network (given
  as a function: ``gan`` sits above), each level only where the error is left large;
* :mod:`painting._texture` — oil-paint texture: procedural bitmaps, a texture file, the
  thin-plate-spline mapping onto each stroke (Im2Painting A.10), the textured render.

Layering: ``painting`` imports ``vectorize`` (the rasterizer, strokes, Bézier geometry) and
``sketchcore``; ``gan`` imports ``painting`` (the painter network's loss); ``sketchify``
composes both (a painter checkpoint or a VGG16 loss comes from ``gan``).

Heavy imports (torch) happen on first use of a name, so ``import painting`` is cheap.
"""

from __future__ import annotations

from sketchcore.lazy import lazy_exports

_NAMES = {
    "Brush": "_brushes", "BRUSHES": "_brushes", "PAINT_STYLES": "_brushes", "PaintParams": "_brushes",
    "guidance_every": "_brushes", "check_render_size": "_brushes", "MAX_RENDER_SIDE": "_brushes",
    "MAX_RENDER_PIXELS": "_brushes", "MAX_FRAME_PIXELS": "_brushes",
    "params_to_strokes": "_params", "grid_init": "_params", "seed_strokes": "_params",
    "shape_penalty": "_params", "logit": "_params",
    "paint_guidance": "_guidance", "painter_loss": "_guidance",
    "paint_optimize": "_optimize", "relocate": "_optimize",
    "render_painting": "_render", "painting_svg": "_render", "animation_gif": "_render",
    "resolve_texture": "_render",
    "TEXTURES": "_texture", "make_texture": "_texture", "load_texture": "_texture", "render_textured": "_texture",
    "stroke_frame": "_texture", "texture_frame": "_texture", "tps": "_texture",
    "solve_colours": "_colours", "colour_weights": "_colours",
    "Painting": "_api", "paint": "_api", "save_painting": "_api",
    "paint_levels": "_levels", "FINETUNE_SIZE": "_levels",
}

__all__ = sorted(_NAMES)


__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
