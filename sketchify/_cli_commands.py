"""The commands of ``sketchify`` (private to the command line): one ``cmd_NAME(args) -> exit
status`` per subcommand, ``args`` the namespace of its parser (:mod:`sketchify._cli_parser`).
``train`` and ``train-painter`` take their argument list instead: their flags come from their
config dataclasses (which need torch).

Every command checks every option before any work (a :class:`sketchify.cli_tools.UsageError`
is ``PROG: error: MESSAGE`` and exit status 2), then runs its inputs one by one
(:func:`sketchify._cli_run.run_each`: a failing input is listed and the rest go on, exit
status 1 when any failed).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from sketchcore.errors import SketchifyError
from ._cli_checks import check_common, check_hatching_layer, check_vector_args, paper_options, style_args, trace_options
from ._cli_run import fail, load_noting, note_working_size, report_failures, run_each, torch_missing, learned_missing
from .cli_tools import (MAX_SIDE_LIMIT, PAINT_SUFFIXES, SKETCH_SUFFIXES, TRACE_SUFFIXES, OutputPlan, UsageError,
                        check_number, check_paths)

__all__ = ["cmd_sketch", "cmd_styles", "cmd_demo", "cmd_trace", "cmd_train", "cmd_paint", "cmd_batch",
           "cmd_train_painter"]


def cmd_sketch(a) -> int:
    """Sketch photos (raster, or SVG by the output's extension / --format svg)."""
    from ._api import sketch
    from sketchcore.io import load_image, save_image
    from ._styles import get_style

    prog = "sketchify"
    try:
        check_paths(a, {"-o": "output"})
        overrides = style_args(a)
        get_style(a.style).ready(overrides)  # every parameter checked, the model loaded: before any work
        plan = OutputPlan(a.inputs, a.output, fmt=a.format, suffixes=SKETCH_SUFFIXES,
                          extras=("_ink.png",) if a.save_ink else ())
        plan.prepare()
    except (ValueError, TypeError, SketchifyError) as exc:
        return fail(prog, exc)
    protect = [f for f in plan.files if f.exists()]

    def work(f, target, notes):
        # max_side shrinks the decode itself; stage: the style's memory is checked from the header
        img = load_noting(load_image, f, notes, max_pixels=a.max_pixels, max_side=a.max_side, stage=a.style)
        note_working_size(f, img, a.max_side, notes)
        if target.suffix.lower() == ".svg":
            from ._vector import save_svg, vectorize

            # the style's parameters apart from the tracer's options (both have a min_length)
            paper = paper_options(a)
            strokes, ink = vectorize(img, style=a.style, max_side=a.max_side, options=trace_options(a),
                                     paper=paper, params=overrides)
            rep = save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=protect, **paper.svg_kwargs())
            if not rep.get("paths"):
                notes.append(f"{target}: the SVG holds no strokes"
                             + (f" in --layers {a.layers}" if a.layers is not None else ""))
        else:
            res = sketch(img, style=a.style, max_side=a.max_side, **overrides)
            save_image(target, res.rendered, protect=protect)
            ink = res.ink
        if a.save_ink:
            save_image(target.with_name(f"{target.stem}_ink.png"), ink, protect=protect)
        return f"wrote {target}" if plan.single else None

    return run_each(prog, plan, work, desc=f"sketch [{a.style}]", quiet=a.quiet, noun="sketch(es)")


def cmd_styles(a) -> int:
    """List the style presets (with --params, every parameter, its default and range)."""
    from ._styles import STYLES, default_style

    default = default_style()
    missing = learned_missing()
    for s in STYLES.values():
        mark = " (default)" if s.name == default else ""
        print(f"{s.name:14s} {s.description}{mark}")
        if s.best_for:
            print(f"{'':14s} best for: {s.best_for}")
        if missing and s.name.startswith("learned"):
            print(f"{'':14s} {missing}")
        if a.params:
            for line in s.describe_params():
                print(f"{'':16s}{line}")
    return 0


def demo_folder(output: str) -> None:
    """Create the demo's output folder (or find it writable), or a UsageError naming it."""
    out = Path(output)
    try:
        if out.exists() and not out.is_dir():
            raise UsageError(f"-o {output} exists and is not a folder")
        parent = out
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            raise UsageError(f"-o {output}: {str(parent)!r} is a file, not a folder")
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"-o {output}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UsageError(f"-o {output}: the folder is not writable")


def cmd_demo(a) -> int:
    """Sketch a sample photo that scikit-image ships (no download) in every style."""
    from .demo import run_demo

    prog = "sketchify demo"
    styles = None
    missing = learned_missing()
    if missing:
        from ._styles import STYLES

        skipped = [n for n in STYLES if n.startswith("learned")]
        styles = [n for n in STYLES if n not in skipped]
        print(f"skipping {', '.join(skipped)}: {missing}", file=sys.stderr)
    try:
        check_paths(a, {"-o": "output"})
        from .demo import SAMPLES

        if a.photo not in SAMPLES:
            raise UsageError(f"--photo must be one of {', '.join(SAMPLES)}, got {a.photo!r}")
        demo_folder(a.output)
        paths = run_demo(a.output, photo=a.photo, styles=styles)
    except (SketchifyError, ValueError) as exc:
        return fail(prog, exc)
    except OSError as exc:  # the folder filled up or went away while the demo wrote it
        return fail(prog, f"cannot write into -o {a.output}: {exc.strerror or exc}")
    for p in paths:
        print(f"wrote {p}")
    return 0


def cmd_trace(a) -> int:
    """Vectorize existing line art (dark lines on light paper) into SVG strokes."""
    from sketchcore.io import load_image
    from ._vector import save_svg, trace

    prog = "sketchify trace"
    try:
        check_paths(a, {"-o": "output"})
        check_common(a)
        check_vector_args(a)
        check_hatching_layer(a, None)
        if a.threshold == "otsu":
            thr = "otsu"
        else:
            try:
                thr = float(a.threshold)
            except ValueError:
                raise UsageError(f"--threshold must be 'otsu' or a number in (0, 1), got {a.threshold!r}") from None
            if not 0 < thr < 1:
                raise UsageError(f"--threshold must be 'otsu' or in (0, 1), got {a.threshold}")
        plan = OutputPlan(a.inputs, a.output, fmt="svg", suffixes=TRACE_SUFFIXES, kind="SVG")
        plan.prepare()
    except (ValueError, SketchifyError) as exc:
        return fail(prog, exc)
    protect = [f for f in plan.files if f.exists()]

    def work(f, target, notes):
        img = load_noting(load_image, f, notes, mode="gray", max_pixels=a.max_pixels, max_side=a.max_side,
                          stage="trace")
        strokes, ink = trace(img, threshold=thr, **trace_options(a, refine_steps=a.refine_steps or 0).kwargs())
        rep = save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=protect,
                       **paper_options(a).svg_kwargs())
        return (f"wrote {target}: {rep['paths']} paths, {rep['segments']} segments, {rep['bytes']} bytes, "
                f"pen-up travel {rep['travel_before']:.0f} -> {rep['travel_after']:.0f} px")

    return run_each(prog, plan, work, desc="trace", quiet=a.quiet)


def cmd_train(argv) -> int:
    """Train the Stage B translator (every TrainConfig field is a flag; see gan.translator)."""
    prog = "sketchify train"
    missing = torch_missing()
    if missing:
        return fail(prog, missing)
    from gan import config_from_args, train

    cfg = config_from_args(argv)
    try:
        res = train(cfg)
    except (FileNotFoundError, ValueError, OSError) as exc:
        return fail(prog, exc)
    print(json.dumps(res, indent=2))
    print(f"model: {Path(cfg.out) / 'model.pt'} (use it with --style learned --set model=PATH)")
    return 0


def _paint_plan(a) -> tuple[OutputPlan, object]:
    """Every option of ``paint`` checked (the painter network and the texture loaded), the
    output folder made: (the output plan, the texture: a name or a file)."""
    from painting import PaintParams, check_render_size

    check_paths(a, {"-o": "output", "--painter": "painter", "--vgg-weights": "vgg_weights",
                    "--texture-file": "texture_file", "--animation": "animation"})
    check_number("--strokes", a.strokes, lo=1, hi=10000, integer=True)
    check_number("--size", a.size, lo=8, hi=1024, integer=True)
    check_number("--steps", a.steps, lo=0, hi=100000, integer=True)
    if a.finetune_steps is not None:
        check_number("--finetune-steps", a.finetune_steps, lo=0, hi=100000, integer=True)
    check_number("--width", a.width, lo=8, hi=MAX_SIDE_LIMIT, integer=True)
    check_render_size(a.width, aspect=1.0)
    if a.frames_every is not None:
        check_number("--frames-every", a.frames_every, lo=1, integer=True)
    check_number("--relocate-every", a.relocate_every, lo=0, integer=True)
    check_number("--seed", a.seed, lo=0, hi=2**63 - 1, integer=True)
    check_common(a)
    PaintParams(strokes=a.strokes, brush=a.brush or "medium", size=a.size, steps=a.steps,
                relocate_every=a.relocate_every)
    if a.vgg_weights is not None and a.perceptual != "vgg16":
        raise UsageError(f"--vgg-weights {a.vgg_weights}: the VGG16 weights are for --perceptual vgg16")
    if a.perceptual == "vgg16":
        from gan import load_vgg16

        load_vgg16(a.vgg_weights)
    if a.painter is not None:
        from gan import cached_painter

        from ._paint import resolve_painter

        try:
            cached_painter(resolve_painter(a.painter))  # loaded once: every photo reuses it
        except (ValueError, OSError) as exc:
            raise UsageError(f"--painter {a.painter}: {exc}") from None
    if a.animation is not None and Path(a.animation).suffix.lower() != ".gif":
        raise UsageError(f"--animation must name a .gif file, got {a.animation!r}")
    check_number("--texture-strength", a.texture_strength, lo=0, hi=1)
    if a.texture_file is not None and a.texture != "none":
        raise UsageError("give --texture NAME or --texture-file PATH, not both")
    from painting import resolve_texture

    texture = Path(a.texture_file) if a.texture_file is not None else a.texture
    try:
        resolve_texture(texture)  # a bad texture file fails here, before any painting
    except (ValueError, SketchifyError) as exc:
        raise UsageError(f"--texture-file: {exc}") from None
    plan = OutputPlan(a.inputs, a.output, fmt=a.format, suffixes=PAINT_SUFFIXES, kind="painting")
    if texture != "none" and any(t.suffix.lower() == ".svg" for t in plan.targets):
        print("note: SVG output keeps flat strokes; the texture applies to raster output", file=sys.stderr)
    plan.prepare()
    return plan, texture


def frames_every(given, strokes: int, width: int, shape) -> int:
    """The animation's strokes per frame: ``given`` (checked against the frames' memory,
    :data:`painting.MAX_FRAME_PIXELS`, before any painting), or about 30 frames, fewer where
    30 would not fit."""
    from painting import MAX_FRAME_PIXELS

    px = width * max(1, round(width * shape[0] / shape[1]))
    fit = max(1, MAX_FRAME_PIXELS // px)  # the most frames that fit
    if given is None:
        return max(1, -(-strokes // min(30, fit)))
    if -(-strokes // given) > fit:
        raise ValueError(f"--frames-every {given} gives {-(-strokes // given)} frames of {px} px; at most {fit} fit "
                         f"at --width {width} (give --frames-every {-(-strokes // fit)} or more, or a smaller --width)")
    return given


def cmd_paint(a) -> int:
    """Paint photos with a few hundred brush strokes (raster or SVG by extension)."""
    prog = "sketchify paint"
    missing = torch_missing()
    if missing:
        return fail(prog, f"painting {missing}")
    from sketchcore.io import load_image
    from ._paint import ESTIMATE_NOTE_SECONDS, paint, save_painting

    try:
        plan, texture = _paint_plan(a)
    except (ValueError, FileNotFoundError, ImportError, SketchifyError) as exc:
        return fail(prog, exc)
    from painting import check_render_size

    protect = [f for f in plan.files if f.exists()]
    quiet_bar = a.quiet or len(plan.files) != 1
    method = a.method or ("network" if a.painter is not None else "levels")

    def work(f, target, notes):
        img = load_noting(load_image, f, notes, max_pixels=a.max_pixels, max_side=a.max_side)
        check_render_size(a.width, aspect=img.shape[0] / img.shape[1])  # before the work
        every = frames_every(a.frames_every, a.strokes, a.width, img.shape) if a.animation else 10
        def estimate(seconds):  # one line, as the work starts, when it will take a while
            if seconds > ESTIMATE_NOTE_SECONDS and not a.quiet:
                fewer = "--steps" if method == "optimize" else "--finetune-steps"
                print(f"note: painting {f.name} will take about {seconds:.0f} s ({a.strokes} strokes at {a.size} px; "
                      f"fewer {fewer} or a smaller --size is faster)", file=sys.stderr, flush=True)

        p = paint(img, strokes=a.strokes, brush=a.brush, size=a.size, steps=a.steps, perceptual=a.perceptual,
                  vgg_weights=a.vgg_weights, painter=a.painter, seed=a.seed, relocate_every=a.relocate_every,
                  progress=not quiet_bar, painter_colours=a.painter_colours, render_width=a.width,
                  estimate=estimate, method=a.method, finetune_steps=a.finetune_steps)
        anim = None
        if a.animation:
            anim = Path(a.animation) if plan.single else plan.out / f"{target.stem}.gif"
        save_painting(target, p, width=a.width, protect=protect, animation=anim, frames_every=every,
                      texture=texture, texture_strength=a.texture_strength)
        return (f"wrote {target}: {len(p.strokes)} strokes, L1 {p.info['l1']:.4f} at "
                f"{p.info['width']}x{p.info['height']}, {p.info['seconds']:.1f} s")

    return run_each(prog, plan, work, desc="paint", quiet=a.quiet)


MEMORY_RE = r"(?i)\s*(auto|\d+(\.\d+)?\s*(b|kb|kib|mb|mib|gb|gib|tb|tib)?)\s*"


def _batch_args(a) -> tuple[dict, str]:
    """Every option of ``batch`` checked, the local cluster sized against this machine (when
    Dask is there; else :func:`sketchify.batch` says it is missing): (the --set overrides, the
    kind of output: sketch, svg or paint)."""
    import re

    check_paths(a, {"-o": "output", "--scheduler": "scheduler"})
    overrides = style_args(a)
    check_number("--workers", a.workers, lo=1, hi=4096, integer=True)
    check_number("--threads-per-worker", a.threads_per_worker, lo=1, hi=1024, integer=True)
    check_number("--retries", a.retries, lo=0, hi=100, integer=True)
    check_number("--task-timeout", a.task_timeout, lo=0, lo_open=True, hi=1e7)
    if a.memory_limit is not None and not re.fullmatch(MEMORY_RE, a.memory_limit):
        raise UsageError(f"--memory-limit must be 'auto' or a size such as 2GB or 500MiB, got {a.memory_limit!r}")
    if a.scheduler is not None and (a.workers is not None or a.memory_limit is not None):
        raise UsageError("--workers and --memory-limit size a local cluster; with --scheduler the "
                         "cluster's own workers run the job")
    kind = "paint" if a.paint else ("svg" if a.svg else "sketch")
    if a.scheduler is None:  # a local cluster: as many workers and as much memory as this machine has
        try:
            from ._batch import local_cluster_size

            local_cluster_size(a.workers, a.threads_per_worker, a.memory_limit or "auto",
                               torch=kind == "paint" or a.style.startswith("learned"),
                               names=("--workers", "--threads-per-worker", "--memory-limit"))
        except ImportError:
            pass  # batch() says that Dask is missing
    if kind == "paint":
        missing = torch_missing()
        if missing:
            raise UsageError(f"--paint {missing}")
        check_number("--strokes", a.strokes, lo=1, hi=10000, integer=True)
        check_number("--steps", a.steps, lo=0, hi=100000, integer=True)
        check_number("--width", a.width, lo=8, hi=MAX_SIDE_LIMIT, integer=True)
        check_number("--seed", a.seed, lo=0, hi=2**63 - 1, integer=True)
    return overrides, kind


def cmd_batch(a) -> int:
    """Sketch a photo library on Dask distributed: resumable (a manifest in OUT), exactly-once
    output names (a.png -> a_png.png, a.jpg -> a_jpg.png, folders mirrored recursively), a bad
    photo or a dead worker does not stop the job. Exit status 1 when any input failed."""
    from ._batch import batch

    prog = "sketchify batch"
    try:
        overrides, kind = _batch_args(a)
        report = batch(a.inputs, a.output, style=a.style, kind=kind, fmt=a.format, overrides=overrides,
                       max_side=a.max_side, max_pixels=a.max_pixels,
                       options=trace_options(a), paper=paper_options(a),
                       paint=dict(strokes=a.strokes, steps=a.steps, seed=a.seed, width=a.width),
                       scheduler=a.scheduler, workers=a.workers, threads_per_worker=a.threads_per_worker,
                       memory_limit=a.memory_limit or "auto", retries=a.retries, task_timeout=a.task_timeout,
                       progress=not a.quiet, dashboard=a.dashboard)
    except (ValueError, TypeError, OSError, SketchifyError) as exc:
        return fail(prog, exc)
    # the summary even with -q (which hides the progress bar): it is the batch's result
    print(f"{prog}: {report.summary()}; manifest in {report.out}/.sketchify-batch/")
    return report_failures(prog, report.failed, report.total)


def cmd_train_painter(argv) -> int:
    """Train the feed-forward painter network (no stroke supervision)."""
    prog = "sketchify train-painter"
    missing = torch_missing()
    if missing:
        return fail(prog, missing)
    from gan import PainterConfig, add_dataclass_flags, train_painter

    ap = argparse.ArgumentParser(prog=prog, description=cmd_train_painter.__doc__)
    add_dataclass_flags(ap, PainterConfig)  # the one config -> flags builder (gan's training kit)
    a = ap.parse_args(argv)
    try:
        cfg = PainterConfig(**vars(a))
    except ValueError as exc:
        return fail(prog, exc)
    try:
        res = train_painter(cfg)
    except (FileNotFoundError, ValueError, OSError) as exc:
        return fail(prog, exc)
    print(json.dumps(res))
    return 0

