"""The ``sketchify`` command line: a thin layer over the public API.

    sketchify INPUT... -o OUT [--style NAME] [--max-side N] [--set KEY=VALUE ...]
    sketchify demo [-o DIR]
    sketchify styles
    sketchify trace DRAWING... -o OUT.svg
    sketchify train --bsds ROOT --cufs ROOT --synth DIR --out RUN_DIR [--steps N ...]
    sketchify compare PHOTOS... [--methods ...] [--bsds ROOT --split val | --gt DIR | --pairs DIR
                      | --cufs ROOT] -o REPORT_DIR
    sketchify paint PHOTO... -o painting.png|.svg [--strokes 300 --style medium --animation a.gif]
    sketchify train-painter --photos DIR --out RUN_DIR [--strokes 300 --decoder fc|lstm ...]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import __version__
from ._errors import SketchifyError
from ._io import DEFAULT_MAX_PIXELS, IMAGE_EXTENSIONS

SUBCOMMANDS = ("demo", "styles", "trace", "train", "compare", "paint", "train-painter")


def _parse_value(text: str):
    """Parse a --set value: JSON numbers, lists, true/false/null; anything else is a string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _parse_overrides(items) -> dict:
    out = {}
    for kv in items:
        key, sep, val = kv.partition("=")
        if not sep or not key:
            raise SketchifyError(f"--set expects KEY=VALUE, got {kv!r}")
        out[key.strip().replace("-", "_")] = _parse_value(val.strip())
    return out


def _expand_inputs(inputs) -> list[Path]:
    files: list[Path] = []
    for s in inputs:
        p = Path(s)
        if p.is_dir():
            files.extend(sorted(q for q in p.iterdir() if q.suffix.lower() in IMAGE_EXTENSIONS))
        else:
            files.append(p)
    return files


def _main_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="sketchify",
        description="Turn photos into pencil and ink sketches. "
        "Subcommands: 'sketchify demo', 'sketchify styles'.",
    )
    ap.add_argument("inputs", nargs="+", metavar="INPUT", help="image files or folders")
    ap.add_argument("-o", "--output", required=True,
                    help="output file (one input) or folder (several inputs, or a folder)")
    ap.add_argument("-s", "--style", default=None,
                    help="style preset (see 'sketchify styles'); default: 'learned' where torch is "
                         "installed (best BSDS500 boundaries), else 'ink'")
    ap.add_argument("--max-side", type=int, default=None,
                    help="downscale so the longer side is at most N pixels")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a style parameter, e.g. --set sigma_c=1.5 (repeatable)")
    ap.add_argument("--format", default="png", choices=["png", "jpg", "tif", "webp", "svg"],
                    help="file format when writing into a folder (default png)")
    _vector_options(ap)
    ap.add_argument("--save-ink", action="store_true",
                    help="also write the ink map (white = ink) as <name>_ink.png")
    ap.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS,
                    help=f"refuse larger images (default {DEFAULT_MAX_PIXELS:,})")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--version", action="version", version=f"sketchify {__version__}")
    return ap


def _vector_options(ap) -> None:
    g = ap.add_argument_group("vector output (an .svg output, or --format svg)")
    g.add_argument("--detail", default="medium", choices=["low", "medium", "high"])
    g.add_argument("--min-length", type=float, default=None, help="drop strokes shorter than this (px)")
    g.add_argument("--tolerance", type=float, default=None, help="fit tolerance (px)")
    g.add_argument("--lam-len", type=float, default=None, help="length regularizer weight")
    g.add_argument("--lam-curv", type=float, default=None, help="curvature regularizer weight")
    g.add_argument("--lam-count", type=float, default=None, help="cost of one more segment")
    g.add_argument("--refine-steps", type=int, default=None,
                   help="gradient refinement steps through the soft rasterizer (needs torch; "
                        "default: 30 for --style learned, else 0)")
    g.add_argument("--paper", default=None, help="physical size: a3, a4, a5, a6, letter, legal")
    g.add_argument("--margin-mm", type=float, default=10.0)
    g.add_argument("--stroke-width", type=float, default=None,
                   help="one stroke width for all paths, in source pixels")


def _vector_kwargs(a) -> dict:
    return dict(detail=a.detail, min_length=a.min_length, tolerance=a.tolerance, lam_len=a.lam_len,
                lam_curv=a.lam_curv, lam_count=a.lam_count, refine_steps=a.refine_steps)


def _svg_kwargs(a) -> dict:
    return dict(paper=a.paper, margin_mm=a.margin_mm, stroke_width=a.stroke_width)


def _check_vector_args(a) -> None:
    from vectorize import PAPER_SIZES_MM

    if a.paper is not None and a.paper.lower() not in PAPER_SIZES_MM:
        raise SketchifyError(f"--paper must be one of {', '.join(PAPER_SIZES_MM)}, got {a.paper!r}")
    for name in ("min_length", "tolerance", "lam_len", "lam_curv", "lam_count", "stroke_width"):
        v = getattr(a, name)
        if v is not None and not (v >= 0):
            raise SketchifyError(f"--{name.replace('_', '-')} must be >= 0, got {v}")
    if a.refine_steps is not None and a.refine_steps < 0:
        raise SketchifyError(f"--refine-steps must be >= 0, got {a.refine_steps}")


def cmd_convert(argv) -> int:
    from tqdm import tqdm

    from ._api import sketch
    from ._io import load_image, save_image
    from ._styles import get_style

    a = _main_parser().parse_args(argv)
    if a.style is None:
        from ._styles import default_style

        a.style = default_style()
    try:
        get_style(a.style)
        overrides = _parse_overrides(a.overrides)
        if a.max_side is not None and a.max_side < 1:
            raise SketchifyError(f"--max-side must be a positive integer, got {a.max_side}")
        # validate the parameters once on a tiny image, so nonsense fails before any work
        import numpy as np

        probe = np.full((16, 16, 3), 0.5, np.float32)
        probe[4:12, 4:12] = 0.1
        sketch(probe, style=a.style, **overrides)
        _check_vector_args(a)
    except (ValueError, TypeError, SketchifyError) as exc:
        print(f"sketchify: error: {exc}", file=sys.stderr)
        return 2
    files = _expand_inputs(a.inputs)
    if not files:
        print("sketchify: error: no input images found", file=sys.stderr)
        return 2
    out = Path(a.output)
    single = len(files) == 1 and Path(a.inputs[0]).is_file() and out.suffix != "" and not out.is_dir()
    if not single:
        if out.exists() and not out.is_dir():
            print(f"sketchify: error: {out} exists and is not a folder; with several inputs "
                  "-o must name a folder", file=sys.stderr)
            return 2
        out.mkdir(parents=True, exist_ok=True)
    protect = [f for f in files if f.exists()]
    failures: list[tuple[Path, str]] = []
    bar = tqdm(files, desc=f"sketch [{a.style}]", unit="img", disable=a.quiet or len(files) < 2,
               file=sys.stderr)
    for f in bar:
        target = out if single else out / f"{f.stem}.{a.format}"
        try:
            img = load_image(f, max_pixels=a.max_pixels)
            if target.suffix.lower() == ".svg":
                from ._vector import save_svg, vectorize

                strokes, ink = vectorize(img, style=a.style, max_side=a.max_side,
                                         **_vector_kwargs(a), **overrides)
                save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=protect, **_svg_kwargs(a))
                if a.save_ink:
                    save_image(target.with_name(f"{target.stem}_ink.png"), ink, protect=protect)
            else:
                res = sketch(img, style=a.style, max_side=a.max_side, **overrides)
                save_image(target, res.rendered, protect=protect)
                if a.save_ink:
                    save_image(target.with_name(f"{target.stem}_ink.png"), res.ink, protect=protect)
        except (SketchifyError, ValueError, TypeError, OSError, MemoryError) as exc:
            failures.append((f, str(exc) or type(exc).__name__))
            continue
        if single and not a.quiet:
            print(f"wrote {target}")
    bar.close()
    n_ok = len(files) - len(failures)
    if not single and not a.quiet:
        print(f"wrote {n_ok} sketch(es) to {out}/")
    return _report_failures("sketchify", failures, len(files))


def _report_failures(prog: str, failures, n_files: int) -> int:
    """List every failed input on stderr; the exit status of a batch."""
    if not failures:
        return 0
    print(f"{prog}: {len(failures)} of {n_files} input(s) failed:", file=sys.stderr)
    for f, msg in failures:
        print(f"  {f}: {msg}", file=sys.stderr)
    return 1


def cmd_styles(argv) -> int:
    ap = argparse.ArgumentParser(prog="sketchify styles", description="List the style presets.")
    ap.add_argument("--params", action="store_true", help="also print every default parameter")
    a = ap.parse_args(argv)
    from ._styles import STYLES

    for s in STYLES.values():
        print(f"{s.name:9s} {s.description}")
        if s.best_for:
            print(f"{'':9s} best for: {s.best_for}")
        if a.params:
            print(f"{'':9s} " + ", ".join(f"{k}={v!r}" for k, v in s.params.items()))
    return 0


def cmd_demo(argv) -> int:
    ap = argparse.ArgumentParser(
        prog="sketchify demo",
        description="Sketch a sample photo that scikit-image ships (no download) in every style.")
    ap.add_argument("-o", "--output", default="sketchify-demo", help="output folder")
    ap.add_argument("--photo", default="astronaut",
                    help="scikit-image sample: astronaut, chelsea, coffee, rocket, ...")
    a = ap.parse_args(argv)
    from .demo import run_demo

    try:
        paths = run_demo(a.output, photo=a.photo)
    except (SketchifyError, ValueError) as exc:
        print(f"sketchify: error: {exc}", file=sys.stderr)
        return 2
    for p in paths:
        print(f"wrote {p}")
    return 0


def cmd_trace(argv) -> int:
    ap = argparse.ArgumentParser(
        prog="sketchify trace",
        description="Vectorize existing line art (dark lines on light paper) into SVG strokes.")
    ap.add_argument("inputs", nargs="+", metavar="DRAWING")
    ap.add_argument("-o", "--output", required=True, help="an .svg file, or a folder")
    ap.add_argument("--threshold", default="otsu", help="'otsu' or a number in (0, 1)")
    ap.add_argument("--max-side", type=int, default=None)
    ap.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS)
    ap.add_argument("-q", "--quiet", action="store_true")
    _vector_options(ap)
    a = ap.parse_args(argv)
    from tqdm import tqdm

    from ._io import load_image
    from ._vector import save_svg, trace

    try:
        _check_vector_args(a)
        thr = a.threshold if a.threshold == "otsu" else float(a.threshold)
        if thr != "otsu" and not 0 < thr < 1:
            raise SketchifyError(f"--threshold must be 'otsu' or in (0, 1), got {a.threshold}")
    except (ValueError, SketchifyError) as exc:
        print(f"sketchify trace: error: {exc}", file=sys.stderr)
        return 2
    files = _expand_inputs(a.inputs)
    out = Path(a.output)
    single = len(files) == 1 and out.suffix.lower() == ".svg"
    if not single:
        out.mkdir(parents=True, exist_ok=True)
    failures = []
    for f in tqdm(files, desc="trace", unit="img", disable=a.quiet or len(files) < 2, file=sys.stderr):
        target = out if single else out / f"{f.stem}.svg"
        try:
            img = load_image(f, mode="gray", max_pixels=a.max_pixels, max_side=a.max_side)
            strokes, ink = trace(img, threshold=thr, **_vector_kwargs(a))
            rep = save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=files, **_svg_kwargs(a))
            if not a.quiet:
                print(f"wrote {target}: {rep['paths']} paths, {rep['segments']} segments, "
                      f"{rep['bytes']} bytes, pen-up travel {rep['travel_before']:.0f} -> "
                      f"{rep['travel_after']:.0f} px")
        except (SketchifyError, ValueError, OSError, MemoryError) as exc:
            failures.append((f, str(exc) or type(exc).__name__))
    return _report_failures("sketchify trace", failures, len(files))


def cmd_train(argv) -> int:
    """Train the Stage B translator (every TrainConfig field is a flag; see gan._train)."""
    try:
        from gan._train import config_from_args, train
    except ImportError as exc:
        print(f"sketchify train: error: needs torch ({exc}); pip install 'sketchify[torch]'", file=sys.stderr)
        return 2
    cfg = config_from_args(argv)
    try:
        res = train(cfg)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"sketchify train: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(res, indent=2))
    print(f"model: {Path(cfg.out) / 'model.pt'} (use it with --style learned --set model=PATH)")
    return 0


def cmd_compare(argv) -> int:
    """Side-by-side comparison of methods on photos, with a report (see evaluation.compare)."""
    from evaluation.compare import DEFAULT_METHODS, METHODS, compare

    ap = argparse.ArgumentParser(
        prog="sketchify compare",
        description="Run methods side by side on photos and write report.md / report.html / results.json.")
    ap.add_argument("photos", nargs="*", metavar="PHOTO", help="photos or folders (default: the ground truth's)")
    ap.add_argument("-o", "--output", required=True, help="report folder")
    ap.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS),
                    help=f"any of: {', '.join(METHODS)}")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--bsds", help="BSDS500 root: score boundaries (ODS/OIS/AP) on --split")
    g.add_argument("--gt", help="folder of BSDS-style .mat boundary files named like the photos")
    g.add_argument("--pairs", help="folder with photos/ and sketches/ (same names): SSIM and edge F")
    g.add_argument("--cufs", help="CUFS root: the 18 held-out photo -> sketch pairs")
    ap.add_argument("--split", default="val")
    ap.add_argument("--subset", type=int, default=None, help="only the first N photos")
    ap.add_argument("--thresholds", type=int, default=15, help="boundary thresholds (99 = full protocol)")
    ap.add_argument("--nproc", type=int, default=1)
    ap.add_argument("--max-side", type=int, default=None)
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)
    bad = [m for m in a.methods if m not in METHODS]
    if bad:
        print(f"sketchify compare: error: unknown method(s) {bad}; choose from {list(METHODS)}", file=sys.stderr)
        return 2
    if a.subset is not None and a.subset < 1 or a.thresholds < 1 or a.nproc < 1:
        print("sketchify compare: error: --subset, --thresholds and --nproc must be >= 1", file=sys.stderr)
        return 2
    photos = _expand_inputs(a.photos)
    if not photos and not (a.bsds or a.pairs or a.cufs):
        print("sketchify compare: error: give photos, or --bsds / --pairs / --cufs", file=sys.stderr)
        return 2
    try:
        res = compare(photos, a.methods, a.output, bsds=a.bsds, split=a.split, gt_dir=a.gt, pairs_dir=a.pairs,
                      cufs=a.cufs, subset=a.subset, thresholds=a.thresholds, nproc=a.nproc,
                      max_side=a.max_side, progress=not a.quiet)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"sketchify compare: error: {exc}", file=sys.stderr)
        return 2
    for m, why in res["skipped"].items():
        print(f"skipped {m}: {why}", file=sys.stderr)
    for f in res["failures"]:
        print(f"failed {f['photo']}{' / ' + f['method'] if f['method'] else ''}: {f['error']}", file=sys.stderr)
    print(f"wrote {Path(a.output) / 'report.md'} ({len(res['photos'])} photos, {len(res['table'])} methods)")
    return 1 if res["failures"] else 0


def cmd_paint(argv) -> int:
    """Paint photos with a few hundred brush strokes (raster or SVG by extension)."""
    from tqdm import tqdm

    from ._paint import paint, save_painting

    ap = argparse.ArgumentParser(prog="sketchify paint",
                                 description="Paint a photo with a few hundred coloured brush strokes (Im2Painting).")
    ap.add_argument("inputs", nargs="+", metavar="PHOTO")
    ap.add_argument("-o", "--output", required=True, help="painting.png|.jpg|.svg, or a folder")
    ap.add_argument("--strokes", type=int, default=300)
    ap.add_argument("--style", default="medium",
                    choices=["smooth", "medium", "coarse", "short", "thin", "short-thin", "noisy"])
    ap.add_argument("--size", type=int, default=128, help="optimisation canvas, longer side (px)")
    ap.add_argument("--steps", type=int, default=300, help="optimisation steps")
    ap.add_argument("--width", type=int, default=512, help="output width (px); height keeps the aspect")
    ap.add_argument("--format", default="png", choices=["png", "jpg", "svg"], help="format when writing a folder")
    ap.add_argument("--perceptual", default="none", choices=["none", "vgg16"])
    ap.add_argument("--vgg-weights", default=None, help="torchvision VGG16 state dict for --perceptual vgg16")
    ap.add_argument("--painter", default=None, help="painter network of 'sketchify train-painter' (+100-step fine-tune)")
    ap.add_argument("--animation", default=None, help="also write the painting process as this .gif")
    ap.add_argument("--frames-every", type=int, default=10, help="animation: a frame every N strokes")
    ap.add_argument("--relocate-every", type=int, default=25,
                    help="re-seed strokes that barely show every N steps where the error is largest (0: never)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS)
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)
    try:
        from vectorize import PaintParams

        PaintParams(strokes=a.strokes, style=a.style, size=a.size, steps=a.steps, relocate_every=a.relocate_every)
        if a.width < 8 or a.frames_every < 1:
            raise ValueError("--width must be >= 8 and --frames-every >= 1")
        if a.perceptual == "vgg16":
            from gan import load_vgg16

            load_vgg16(a.vgg_weights)
        if a.painter:
            from gan import load_painter

            load_painter(a.painter)
    except (ValueError, FileNotFoundError, ImportError) as exc:
        print(f"sketchify paint: error: {exc}", file=sys.stderr)
        return 2
    files = _expand_inputs(a.inputs)
    out = Path(a.output)
    single = len(files) == 1 and out.suffix.lower() in (".png", ".jpg", ".jpeg", ".svg")
    if not single:
        out.mkdir(parents=True, exist_ok=True)
    from ._io import load_image

    failures = []
    for f in tqdm(files, desc="paint", unit="img", disable=a.quiet or len(files) < 2, file=sys.stderr):
        target = out if single else out / f"{f.stem}.{a.format}"
        try:
            img = load_image(f, max_pixels=a.max_pixels)
            p = paint(img, strokes=a.strokes, style=a.style, size=a.size, steps=a.steps, perceptual=a.perceptual,
                      vgg_weights=a.vgg_weights, painter=a.painter, seed=a.seed, relocate_every=a.relocate_every,
                      progress=not a.quiet and len(files) == 1)
            anim = None
            if a.animation:
                anim = Path(a.animation) if single else out / f"{f.stem}.gif"
            save_painting(target, p, width=a.width, protect=files, animation=anim, frames_every=a.frames_every)
            if not a.quiet:
                print(f"wrote {target}: {len(p.strokes)} strokes, L1 {p.info['l1']:.4f} at "
                      f"{p.info['width']}x{p.info['height']}, {p.info['seconds']:.1f} s")
        except (SketchifyError, ValueError, OSError, MemoryError) as exc:
            failures.append((f, str(exc) or type(exc).__name__))
    return _report_failures("sketchify paint", failures, len(files))


def cmd_train_painter(argv) -> int:
    """Train the feed-forward painter network (no stroke supervision)."""
    import dataclasses

    try:
        import torch

        from gan import PainterConfig, train_painter
        from vectorize import PAINT_STYLES, guidance_every, paint_guidance, params_to_strokes
    except ImportError as exc:
        print(f"sketchify train-painter: error: needs torch ({exc})", file=sys.stderr)
        return 2
    ap = argparse.ArgumentParser(prog="sketchify train-painter", description=cmd_train_painter.__doc__)
    for f in dataclasses.fields(PainterConfig):
        typ = {"int": int, "float": float, "bool": lambda s: s.lower() in ("1", "true", "yes")}.get(str(f.type), str)
        ap.add_argument("--" + f.name.replace("_", "-"), type=typ, default=f.default)
    a = ap.parse_args(argv)
    try:
        cfg = PainterConfig(**vars(a))
        if cfg.style not in PAINT_STYLES:
            raise ValueError(f"style must be one of {list(PAINT_STYLES)}")
    except ValueError as exc:
        print(f"sketchify train-painter: error: {exc}", file=sys.stderr)
        return 2
    every = guidance_every(cfg.style, cfg.strokes)

    def loss_fn(params, photos):
        total = 0.0
        for p, x in zip(params, photos):
            ctrl, rad, op, col = params_to_strokes(p, cfg.size, cfg.size)
            total = total + paint_guidance(ctrl, rad, op, col, x[None], every=every)[1]
        return total / len(params)

    try:
        res = train_painter(cfg, loss_fn)
    except (FileNotFoundError, ValueError, OSError) as exc:
        print(f"sketchify train-painter: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(res))
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        return {"demo": cmd_demo, "styles": cmd_styles, "trace": cmd_trace,
                "train": cmd_train, "compare": cmd_compare, "paint": cmd_paint,
                "train-painter": cmd_train_painter}[argv[0]](argv[1:])
    if not argv:
        _main_parser().print_help()
        return 2
    return cmd_convert(argv)


if __name__ == "__main__":
    sys.exit(main())
