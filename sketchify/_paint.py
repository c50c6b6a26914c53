"""Public API: photo -> painting of a few hundred coloured brush strokes (Im2Painting).

The painting itself lives in :mod:`painting`; this Face adds what needs ``gan`` (a painter
network's strokes as the start, the VGG16 perceptual loss) and reads photos from files.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from painting import Painting
from ._options import ESTIMATE_NOTE_SECONDS  # noqa: F401  (the command line's paint estimate)

__all__ = ["Painting", "paint", "save_painting", "PAINT_MEMORY_HINT", "RENDER_MEMORY_HINT", "check_paint_memory",
           "check_render_memory", "PAINT_METHODS", "levels_finetune"]

#: how :func:`paint` paints: ``levels`` (the default since 2026-12-20: the painter network
#: coarse to fine, :func:`painting.paint_levels`, then a short fine-tune), ``network`` (the
#: network's strokes in one pass, then ``finetune_steps``) and ``optimize`` (Im2Painting's
#: direct optimisation of ``strokes`` strokes from a grid, the economical 300-stroke mode:
#: the closest at 128 px, about 10x the time; docs/results.md, "Painting at scale")
PAINT_METHODS = ("levels", "network", "optimize")


def levels_finetune(size: int) -> int:
    """The fine-tune steps of each level of ``method="levels"`` when none are given (each
    level's strokes over the coarser levels, at the level's resolution), measured on the first
    BSDS500 val photos with 2 threads (docs/results.md, "Painting at scale"): 50 on a canvas of
    at most 128 px (one level: L1 0.0256 in 3.8 s, against 0.0436 without), 30 up to 512 px
    (2,000 strokes: 0.0287 in 20.8 s), 20 above (1024 px, 5,000 strokes: 0.0320 in 55 s)."""
    return 50 if size <= 128 else 30 if size <= 512 else 20


#: what lowers the memory of a painting
PAINT_MEMORY_HINT = "use fewer strokes (--strokes N / strokes=N) or a smaller canvas (--size N / size=N)"
#: what lowers the memory of drawing it
RENDER_MEMORY_HINT = "use fewer strokes (--strokes N / strokes=N) or a smaller output (--width N / width=N)"
#: words of torch's (and NumPy's) out-of-memory errors
_OOM_WORDS = ("can't allocate memory", "out of memory", "defaultcpuallocator", "unable to allocate")


def _canvas(shape, size: int) -> tuple[int, int]:
    """(width, height) of the optimisation canvas of a photo of ``shape``, as
    :func:`painting.paint_optimize` makes it (longer side ``size``, each side >= 8 px)."""
    h0, w0 = shape[:2]
    s = size / max(h0, w0)
    return max(8, round(w0 * s)), max(8, round(h0 * s))


def check_paint_memory(shape, *, strokes: int, size: int, path=None) -> int:
    """Refuse, before any work, a painting of ``strokes`` strokes on the canvas of a photo of
    ``shape`` (H, W[, C]) at ``size`` whose estimated memory
    (``sketchcore.memory.MEMORY_MODEL["paint"]``: bytes per stroke and canvas pixel) is more
    than the machine can give; returns the estimate (bytes).

    Raises:
        MemoryLimitError: the message names the file, the estimate, the available memory and
            :data:`PAINT_MEMORY_HINT`.
    """
    from sketchcore.memory import check_stage

    w, h = _canvas(shape, size)
    return check_stage("paint", int(strokes) * w * h, path=path, hint=PAINT_MEMORY_HINT,
                       what=f"painting {strokes} strokes on a {w}x{h} canvas")


def check_render_memory(aspect: float, *, strokes: int, width: int | None, path=None) -> int:
    """Refuse drawing ``strokes`` strokes at ``width`` px (None: 512) of a painting of aspect
    ``aspect`` (height / width) whose estimated memory (``MEMORY_MODEL["render"]``: bytes per
    stroke and output pixel) is more than the machine can give; returns the estimate (bytes).

    Raises:
        MemoryLimitError: with :data:`RENDER_MEMORY_HINT`.
    """
    from sketchcore.memory import check_stage

    w = 512 if width is None else int(width)
    h = max(1, round(w * float(aspect)))
    return check_stage("render", int(strokes) * w * h, path=path, hint=RENDER_MEMORY_HINT,
                       what=f"drawing {strokes} strokes at {w}x{h}")


def save_painting(path, result: Painting, *, width: int | None = None, **kw):
    """:func:`painting.save_painting`, after the memory of drawing ``result`` at ``width`` is
    checked (:func:`check_render_memory`; an SVG without animation draws nothing), with an
    out-of-memory error turned into :class:`sketchcore.errors.MemoryLimitError`."""
    import painting

    if Path(path).suffix.lower() != ".svg" or kw.get("animation") is not None:
        meta = getattr(result.strokes, "meta", {}) or {}
        aspect = float(meta.get("height", 3)) / float(meta.get("width", 4) or 4)
        check_render_memory(aspect, strokes=len(result.strokes), width=width, path=path)
    try:
        return painting.save_painting(path, result, width=width, **kw)
    except (RuntimeError, MemoryError) as exc:
        if not _is_oom(exc):
            raise
        from sketchcore.errors import MemoryLimitError

        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise MemoryLimitError(path, f"drawing the painting ran out of memory ({first}); "
                                     f"{RENDER_MEMORY_HINT}") from exc


def _is_oom(exc: BaseException) -> bool:
    if isinstance(exc, MemoryError):
        return True
    msg = str(exc).lower()
    return type(exc).__name__ == "OutOfMemoryError" or any(w in msg for w in _OOM_WORDS)


def _perceptual(kind: str, vgg_weights=None):
    if kind == "none":
        return None
    from gan import PerceptualLoss

    if kind == "vgg16":
        loss = PerceptualLoss("vgg16", vgg_weights)
        return lambda pred, target: loss(pred, target)
    raise ValueError(f"perceptual must be 'none' or 'vgg16' for painting, got {kind!r} "
                     "(the discriminator features of training need a discriminator)")


def _brush_argument(brush, style) -> str:
    """``brush``, or the deprecated ``style`` (a DeprecationWarning; an unknown one names it)."""
    if style is None:
        return brush
    from sketchcore.checks import check_in
    from painting import BRUSHES

    warnings.warn("paint(style=...) is deprecated; use brush=... (sketch(style=...) names a preset, "
                  "paint's option a brush schedule)", DeprecationWarning, stacklevel=3)
    return check_in(style, "style", tuple(BRUSHES))


def _photo(image) -> np.ndarray:
    """A path or an array as float32 RGB (H, W, 3) in [0, 1] (:func:`sketchcore.prepare_image`:
    gray repeated, transparency composited on white paper, as for the sketch styles)."""
    from sketchcore.photo import prepare_image

    return prepare_image(image, mode="rgb").image


def resolve_painter(painter):
    """The checkpoint path of a ``painter`` argument: ``"default"`` is the network shipped with
    the package (``gan.DEFAULT_PAINTER``); anything else is a path."""
    if isinstance(painter, str) and painter == "default":
        from gan import DEFAULT_PAINTER

        return DEFAULT_PAINTER
    return painter


def paint(image, *, strokes: int = 300, brush: str | None = None, size: int = 128, steps: int = 300,
          lr: float = 0.05, perceptual: str = "none", vgg_weights=None, painter=None,
          finetune_steps: int | None = None, seed: int = 0, progress: bool = False,
          relocate_every: int = 25, backend: str = "auto", style: str | None = None,
          painter_colours: str = "solve", render_width: int | None = None, estimate=None,
          method: str | None = None):
    """Paint a photo with at most ``strokes`` brush strokes.

    ``method`` (:data:`PAINT_METHODS`; None: ``network`` with a ``painter``, else ``levels``):
    ``levels``, coarse to fine with the painter network (:func:`painting.paint_levels`), each
    level's strokes then tuned ``finetune_steps`` (None: :func:`levels_finetune`; with ``lr``)
    at its resolution; ``network``, its strokes in one pass, then ``finetune_steps`` (None:
    100); ``optimize``, Im2Painting's direct optimisation of ``steps`` steps from a grid.

    Every argument is checked before any work (a ValueError names it): ``image`` a path or a
    float array (H, W), (H, W, 3) or (H, W, 4) with finite values in [0, 1] (gray is repeated
    to RGB, alpha is dropped); ``strokes`` an integer in [1, 10000], ``size`` in [16, 1024],
    ``steps`` and ``finetune_steps`` in [0, 100000], ``relocate_every`` in [0, 100000], ``lr``
    in (0, 10], ``seed`` an integer in [0, 2**63 - 1] or a ``numpy.random.Generator`` (one
    integer is drawn from it). Render sizes are bounded in :func:`painting.render_painting`
    (each side <= 16384 px, <= 2**24 px in all; see :func:`painting.check_render_size`).

    Args:
        image: a path or float32 RGB (H, W, 3) in [0, 1].
        brush: the brush schedule: ``smooth``, ``medium``, ``coarse``, ``short``, ``thin``,
            ``short-thin`` or ``noisy`` (:data:`painting.BRUSHES`).
        size: longer side of the optimisation canvas (the paper: 128); the result renders at
            any size and keeps the photo's aspect ratio.
        steps: direct-optimisation steps from the grid initialisation (``method="optimize"``
            only).
        perceptual: ``"none"`` (guidance L1 only) or ``"vgg16"`` with ``vgg_weights`` (a
            torchvision state dict the user gives; nothing is downloaded).
        painter: a painter-network checkpoint of ``sketchify train-painter``, or
            ``"default"``: the one shipped with the package (``gan/weights/painter.pt``, see its
            model card); None: the shipped one for ``levels``.
        painter_colours: ``"solve"`` (default): the network's strokes get the colours in
            [0, 1] that minimise the squared error for their shapes
            (:func:`painting.solve_colours`: a bounded least-squares problem of one unknown
            per stroke and channel, no rendering); ``"network"``: the colours the network
            predicts.
        relocate_every: re-seed strokes that barely show every this many steps (0: never;
            see :class:`painting.PaintParams`).
        backend: ``"auto"`` (the fused numba kernel on CPU when numba is installed), ``"numba"``
            or ``"torch"`` (see :func:`painting.paint_guidance`).
        style: deprecated name of ``brush`` (a DeprecationWarning).
        render_width: the width the painting will be drawn at (:func:`save_painting`); when
            given, the memory of drawing it is checked with the painting's, before any work.
        estimate: optional ``estimate(seconds)``, called once after the first optimisation
            steps with the time the whole optimisation will take at their pace (the command
            line prints it when it is more than :data:`ESTIMATE_NOTE_SECONDS`).

    Returns:
        :class:`painting.Painting` (strokes and info: loss history, final L1, seconds).

    Raises:
        MemoryLimitError: (a ValueError and a MemoryError) the estimated memory of the
            painting (``sketchcore.memory.MEMORY_MODEL["paint"]``, per stroke and canvas pixel)
            is more than the machine can give, checked before any work; or the optimisation
            ran out of memory all the same (torch's "can't allocate memory" / "out of memory"):
            the message says to use fewer ``strokes`` or a smaller ``size``.

    Example:
        >>> import sketchify
        >>> from sketchify.demo import sample_photo
        >>> p = sketchify.paint(sample_photo("coffee"), strokes=16, size=32, steps=5)
        >>> p.render(64).shape
        (42, 64, 3)
    """
    import time

    method, brush, finetune_steps = _method_defaults(method, painter, brush, style, finetune_steps, size)
    params, finetune_steps, progress = _check_paint_args(
        brush=brush, seed=seed, perceptual=perceptual, backend=backend, painter_colours=painter_colours,
        finetune_steps=finetune_steps, progress=progress, painter=painter, strokes=strokes, size=size, steps=steps,
        lr=lr, relocate_every=relocate_every)
    path = image if isinstance(image, (str, Path)) else None
    img = _photo(image)
    if method == "levels":
        if perceptual != "none":
            raise ValueError(f"perceptual={perceptual!r} is for method='optimize' or 'network' (the levels' "
                             "fine-tune is the canvas' L1)")
        return _levels(img, params, painter, finetune_steps, path=path, render_width=render_width,
                       estimate=estimate)
    if method == "optimize":
        painter = None
    elif painter is None:  # method "network": the shipped network unless another is given
        painter = "default"
    if painter is None:
        check_paint_memory(img.shape, strokes=params.strokes, size=params.size, path=path)
        if render_width is not None:
            check_render_memory(img.shape[0] / img.shape[1], strokes=params.strokes, width=render_width, path=path)
    init = None
    t0 = time.perf_counter()
    if painter is not None:
        init, params = _network_start(painter, img, params, finetune_steps, path)
    colours = "solve" if painter is not None and painter_colours == "solve" else "given"
    result = _optimise(img, params, perceptual=perceptual, vgg_weights=vgg_weights, init=init, progress=progress,
                       backend=backend, colours=colours, path=path, estimate=estimate)
    result.info["seconds"] = time.perf_counter() - t0
    return result


def _method_defaults(method, painter, brush, style, finetune_steps, size):
    """(method, brush, fine-tune steps) of :func:`paint` with their defaults filled in: the
    method ``network`` with a ``painter``, else ``levels``; the brush ``coarse`` for the
    levels (their fine-tune is the final canvas' L1), else ``medium``; the steps
    :func:`levels_finetune` for the levels, else 100."""
    from sketchcore.checks import check_in

    method = check_in("network" if method is None and painter is not None else method or "levels", "method",
                      PAINT_METHODS)
    brush = _brush_argument(brush, style) or ("coarse" if method == "levels" else "medium")
    if finetune_steps is None:
        finetune_steps = levels_finetune(size) if method == "levels" and isinstance(size, int) else 100
    return method, brush, finetune_steps


def _check_paint_args(*, brush, seed, perceptual, backend, painter_colours, finetune_steps, progress, painter,
                      strokes, size, steps, lr, relocate_every):
    """Every argument of :func:`paint` but the photo, checked before any work (a ValueError
    names it): (the optimisation's :class:`painting.PaintParams`, ``finetune_steps``,
    ``progress``). A ``numpy.random.Generator`` seed gives one integer."""
    import os

    import painting
    from sketchcore.checks import check_bool, check_in, check_int, check_seed

    seed = check_seed(seed, "seed")
    if isinstance(seed, np.random.Generator):
        seed = int(seed.integers(0, 2**63 - 1))
    check_in(perceptual, "perceptual", ("none", "vgg16"))
    check_in(backend, "backend", ("auto", "numba", "torch"))
    check_in(painter_colours, "painter_colours", ("solve", "network"))
    finetune_steps = check_int(finetune_steps, "finetune_steps", 0, 100_000)
    progress = check_bool(progress, "progress")
    if painter is not None and not isinstance(painter, (str, os.PathLike)):
        raise ValueError(f"painter must be None or a checkpoint path, got {painter!r}")
    # every optimisation setting, before the photo is read
    params = painting.PaintParams(strokes=strokes, brush=brush, size=size, steps=steps, lr=lr, seed=seed,
                                  relocate_every=relocate_every)
    return params, finetune_steps, progress


def _levels(img: np.ndarray, params, painter, finetune_steps: int, *, path, render_width, estimate) -> Painting:
    """``method="levels"``: :func:`painting.paint_levels` with the painter network (the shipped
    one when ``painter`` is None), memory checked first, out-of-memory errors as
    :class:`sketchcore.errors.MemoryLimitError`."""
    from gan import cached_painter
    from painting import FINETUNE_SIZE, paint_levels

    net, _ = cached_painter(resolve_painter("default" if painter is None else painter))
    aspect = img.shape[0] / img.shape[1]
    check_paint_memory(img.shape, strokes=params.strokes, size=min(params.size, FINETUNE_SIZE), path=path)
    for width in {params.size if aspect <= 1 else round(params.size / aspect), render_width} - {None}:
        check_render_memory(aspect, strokes=params.strokes, width=width, path=path)  # the levels' canvas too
    try:
        return paint_levels(img, net.eval(), strokes=params.strokes, size=params.size, level_steps=finetune_steps,
                            finetune_lr=params.lr, seed=params.seed, estimate=estimate)
    except (RuntimeError, MemoryError) as exc:
        if not _is_oom(exc):
            raise
        from sketchcore.errors import MemoryLimitError

        raise MemoryLimitError(path, f"painting {params.strokes} strokes coarse to fine ran out of memory; "
                                     f"{PAINT_MEMORY_HINT}") from exc


def _network_start(painter, img: np.ndarray, params, finetune_steps: int, path):
    """The painter network's strokes for ``img`` (its memory checked first), and the
    parameters of the fine-tune from them: the network decides the stroke count, and
    ``finetune_steps`` replaces ``steps``."""
    from gan import cached_painter

    net, _ = cached_painter(resolve_painter(painter))
    check_paint_memory(img.shape, strokes=net.strokes, size=params.size, path=path)
    init = net.paint(img)
    return init, params.replace(strokes=net.strokes, steps=finetune_steps)


def _optimise(img: np.ndarray, params, *, perceptual, vgg_weights, init, progress, backend, colours, path,
              estimate=None):
    """:func:`painting.paint` (with the ``perceptual`` loss of :func:`_perceptual`), an
    out-of-memory error turned into :class:`sketchcore.errors.MemoryLimitError` (with
    :data:`PAINT_MEMORY_HINT`)."""
    import painting

    try:
        return painting.paint(img, params, perceptual=_perceptual(perceptual, vgg_weights), init=init,
                              progress=progress, backend=backend, colours=colours, estimate=estimate)
    except (RuntimeError, MemoryError) as exc:  # torch.OutOfMemoryError is a RuntimeError
        if not _is_oom(exc):
            raise
        from sketchcore.errors import MemoryLimitError

        w, h = _canvas(img.shape, params.size)
        raise MemoryLimitError(path, f"painting {params.strokes} strokes on a {w}x{h} canvas ran out of memory "
                                     f"({str(exc).splitlines()[0] if str(exc) else type(exc).__name__}); "
                                     f"{PAINT_MEMORY_HINT}") from exc
