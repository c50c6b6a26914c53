"""Public API: photo -> painting of a few hundred coloured brush strokes (Im2Painting)."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from sketchcore.io import load_image

__all__ = ["Painting", "paint", "save_painting"]


class Painting(NamedTuple):
    """Result of :func:`paint`: the strokes (pixels of the optimisation canvas, ``meta`` has
    its width/height) and ``info`` (loss history, final L1, time)."""

    strokes: object
    info: dict

    def render(self, width: int | None = None, height: int | None = None, **kw):
        from vectorize import render_painting

        return render_painting(self.strokes, width, height, **kw)

    def svg(self, width: int | None = None) -> str:
        from vectorize import painting_svg

        return painting_svg(self.strokes, width)


def _perceptual(kind: str, vgg_weights=None):
    if kind == "none":
        return None
    from gan import PerceptualLoss

    if kind == "vgg16":
        loss = PerceptualLoss("vgg16", vgg_weights)
        return lambda pred, target: loss(pred, target)
    raise ValueError(f"perceptual must be 'none' or 'vgg16' for painting, got {kind!r} "
                     "(the discriminator features of training need a discriminator)")


def paint(image, *, strokes: int = 300, style: str = "medium", size: int = 128, steps: int = 300,
          lr: float = 0.05, perceptual: str = "none", vgg_weights=None, painter=None,
          finetune_steps: int = 100, seed: int = 0, progress: bool = False,
          relocate_every: int = 25, backend: str = "auto") -> Painting:
    """Paint a photo with ``strokes`` brush strokes.

    Every argument is checked before any work (a ValueError names it): ``image`` a path or a
    float array (H, W), (H, W, 3) or (H, W, 4) with finite values in [0, 1] (gray is repeated
    to RGB, alpha is dropped); ``strokes`` an integer in [1, 10000], ``size`` in [16, 1024],
    ``steps`` and ``finetune_steps`` in [0, 100000], ``relocate_every`` in [0, 100000], ``lr``
    in (0, 10], ``seed`` an integer in [0, 2**63 - 1] or a ``numpy.random.Generator`` (one
    integer is drawn from it). Render sizes are bounded in :func:`vectorize.render_painting`
    (each side <= 16384 px, <= 2**24 px in all; see ``vectorize._paint.check_render_size``).

    Args:
        image: a path or float32 RGB (H, W, 3) in [0, 1].
        style: ``smooth``, ``medium``, ``coarse``, ``short``, ``thin``, ``short-thin`` or
            ``noisy`` (see :mod:`vectorize._paint`).
        size: longer side of the optimisation canvas (the paper: 128); the result renders at
            any size and keeps the photo's aspect ratio.
        steps: direct-optimisation steps from the grid initialisation (ignored with
            ``painter``, which runs ``finetune_steps`` from the network's strokes instead).
        perceptual: ``"none"`` (guidance L1 only) or ``"vgg16"`` with ``vgg_weights`` (a
            torchvision state dict the user gives; nothing is downloaded).
        painter: a painter-network checkpoint of ``sketchify train-painter`` (optional).
        relocate_every: re-seed strokes that barely show every this many steps (0: never;
            see :class:`vectorize.PaintParams`).
        backend: ``"auto"`` (the fused numba kernel on CPU when numba is installed), ``"numba"``
            or ``"torch"`` (see :func:`vectorize.paint_guidance`).

    Example:
        >>> import sketchify
        >>> from sketchify.demo import sample_photo
        >>> p = sketchify.paint(sample_photo("coffee"), strokes=16, size=32, steps=5)
        >>> p.render(64).shape
        (42, 64, 3)
    """
    import os
    import time

    from sketchcore.checks import check_bool, check_in, check_int, check_seed
    from vectorize import PaintParams, paint_optimize

    from ._api import check_image_arg

    seed = check_seed(seed, "seed")
    if isinstance(seed, np.random.Generator):
        seed = int(seed.integers(0, 2**63 - 1))
    check_in(perceptual, "perceptual", ("none", "vgg16"))
    check_in(backend, "backend", ("auto", "numba", "torch"))
    finetune_steps = check_int(finetune_steps, "finetune_steps", 0, 100_000)
    progress = check_bool(progress, "progress")
    if painter is not None and not isinstance(painter, (str, os.PathLike)):
        raise ValueError(f"painter must be None or a checkpoint path, got {painter!r}")
    # every optimisation setting, before the photo is read
    PaintParams(strokes=strokes, style=style, size=size, steps=steps, lr=lr, seed=seed,
                relocate_every=relocate_every)
    if isinstance(image, (str, Path)):
        img = load_image(image)
        if img.ndim == 2:
            img = np.repeat(img[..., None], 3, axis=2)
    else:
        img = check_image_arg(image, rgb=True)
    img = img[..., :3]
    init = None
    t0 = time.perf_counter()
    if painter is not None:
        from gan import load_painter

        net, _ = load_painter(painter)
        strokes = net.strokes  # the network decides the stroke count
        init = net.paint(img)
        steps = finetune_steps
    params = PaintParams(strokes=strokes, style=style, size=size, steps=steps, lr=lr, seed=seed,
                         relocate_every=relocate_every)
    s, info = paint_optimize(img, params, perceptual=_perceptual(perceptual, vgg_weights), init=init,
                             progress=progress, backend=backend)
    info["seconds"] = time.perf_counter() - t0
    info.pop("params", None)
    return Painting(s, info)


def save_painting(path, painting: Painting, *, width: int | None = None, protect=(),
                  animation=None, frames_every: int = 10) -> Path:
    """Write a painting as PNG/JPEG (rendered at ``width``) or SVG (by extension), atomically;
    ``animation`` (a .gif path) also writes the painting process, a frame every
    ``frames_every`` strokes. ``width``: None (512) or an integer in [1, 16384], at most
    2**24 px with the painting's aspect (checked before anything is rendered)."""
    from vectorize._paint import check_render_size

    from sketchcore.io import atomic_write_bytes, save_image

    check_render_size(width)
    p = Path(path)
    w = width or 512
    # one render gives both the image and the animation's frames
    img, frames = painting.render(w, frames_every=frames_every) if animation is not None else (None, None)
    if p.suffix.lower() == ".svg":
        atomic_write_bytes(p, painting.svg(w).encode(), protect=protect)
    else:
        save_image(p, painting.render(w) if img is None else img, protect=protect)
    if animation is not None:
        import io

        from PIL import Image

        ims = [Image.fromarray((np.clip(f, 0, 1) * 255 + 0.5).astype(np.uint8)) for f in frames]
        ims += [ims[-1]] * 5  # hold the finished painting
        buf = io.BytesIO()
        ims[0].save(buf, format="GIF", save_all=True, append_images=ims[1:], duration=80, loop=0)
        atomic_write_bytes(animation, buf.getvalue(), protect=protect)
    return p
