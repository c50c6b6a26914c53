"""The parser of ``sketchify`` (private to the command line): one builder per subcommand
(``add_NAME(sub)``, ``sub`` the subparsers of :func:`sketchify.cli.build_parser`, which calls
them in :data:`BUILDERS` order: the order of ``sketchify --help``), and the option groups that
several share (:func:`sketch_arguments`, :func:`vector_options`). Each subcommand's parser
carries its command (``func``) and, for its ``--help``, the command's docstring."""

from __future__ import annotations

import argparse

from sketchcore.io import DEFAULT_MAX_PIXELS
from ._cli_commands import (cmd_batch, cmd_demo, cmd_paint, cmd_sketch, cmd_styles, cmd_trace, cmd_train,
                            cmd_train_painter)
from .cli_tools import DEFAULT_MAX_SIDE, MAX_SIDE_LIMIT, max_side_arg

__all__ = ["BUILDERS", "sketch_arguments", "vector_options", "add_sketch", "add_demo", "add_styles", "add_trace",
           "add_paint", "add_batch", "add_raw_commands"]


def sketch_arguments(ap: argparse.ArgumentParser) -> argparse.ArgumentParser:
    ap.add_argument("inputs", nargs="+", metavar="INPUT", help="image files or folders")
    ap.add_argument("-o", "--output", required=True,
                    help="output file (one input; .png .jpg .tif .webp .bmp or .svg) or folder")
    ap.add_argument("-s", "--style", default=None,
                    help="style preset (see 'sketchify styles'); default: ink")
    ap.add_argument("--max-side", type=max_side_arg, default=DEFAULT_MAX_SIDE, metavar="N",
                    help=f"work at most N pixels on the longer side (1..{MAX_SIDE_LIMIT}; default "
                         f"{DEFAULT_MAX_SIDE}: about 4 s of drawing for a 12 MP photo; 'full': the photo's own size)")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a style parameter, e.g. --set sigma_c=1.5 (repeatable; ranges: "
                         "'sketchify styles --params')")
    ap.add_argument("--format", default="png", choices=["png", "jpg", "tif", "webp", "svg"],
                    help="file format when writing into a folder (default png)")
    vector_options(ap, "vector output (an .svg output, or --format svg)")
    ap.add_argument("--save-ink", action="store_true",
                    help="also write the ink map (white = ink) as <name>_ink.png")
    ap.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS,
                    help=f"refuse larger images (>= 1; default {DEFAULT_MAX_PIXELS:,})")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return ap


def vector_options(ap, title: str) -> None:
    g = ap.add_argument_group(title)
    g.add_argument("--detail", default="medium", choices=["low", "medium", "high"],
                   help="how much small detail the tracer keeps (default medium)")
    g.add_argument("--min-length", type=float, default=None,
                   help="drop strokes shorter than this (px, 0..10000)")
    g.add_argument("--tolerance", type=float, default=None, help="fit tolerance (px, > 0, <= 100)")
    g.add_argument("--lam-len", type=float, default=None, help="length regularizer weight (0..1000)")
    g.add_argument("--lam-curv", type=float, default=None, help="curvature regularizer weight (0..1000)")
    g.add_argument("--lam-count", type=float, default=None, help="cost of one more segment (0..1000)")
    g.add_argument("--refine-steps", type=int, default=None,
                   help="gradient refinement steps through the soft rasterizer (0..1000; needs torch; "
                        "default: the style's, see 'sketchify styles')")
    g.add_argument("--paper", default=None, help="physical size: a3, a4, a5, a6, letter, legal")
    g.add_argument("--margin-mm", type=float, default=10.0, help="paper margin (mm, 0..100; default 10)")
    g.add_argument("--stroke-width", type=float, default=None,
                   help="one stroke width for all paths, in source pixels (> 0, <= 1000; --width-mode variable)")
    g.add_argument("--pen-width", type=float, default=None, metavar="MM",
                   help="the pen's width in mm for every path (> 0, <= 20; default 0.3 with --paper)")
    g.add_argument("--width-mode", default=None, choices=["pen", "variable"],
                   help="pen: one pen width per layer (default with --paper); variable: each stroke's "
                        "own width, for screen art (default without --paper)")
    g.add_argument("--hatching", default="auto", choices=["auto", "on", "off"],
                   help="tone as hatching strokes: auto = for pencil, shaded, learned-pencil and xdog (their "
                        "tone or fills); on = also split a drawing's filled areas; off = trace the whole ink map")
    g.add_argument("--hatch-spacing", type=float, default=None, metavar="PX",
                   help="densest hatching line spacing, source px (0.5..1000; default longer side / 200, >= 2)")
    g.add_argument("--hatch-direction", default="fixed", choices=["fixed", "flow"],
                   help="hatching at fixed angles, or as continuous streamlines along the photo's flow")
    g.add_argument("--tone", default="hatch", choices=["hatch", "stipple", "single-line"],
                   help="the tone as hatching, as stipples (dots a pen can plot), or as one continuous "
                        "line through the stipples")
    g.add_argument("--ink", default="black", choices=["black", "preview"],
                   help="stroke colours: black (default: as the pen plots it), or preview (each plotter "
                        "layer in its own colour, to tell them apart on screen)")
    g.add_argument("--layers", default=None, metavar="NAMES",
                   help="Inkscape/vpype layers to write: 'all', 'one', or names among outlines, detail, "
                        "hatching, comma-separated (default: all with --paper, else one)")


def add_sketch(sub) -> None:
    """``sketch INPUT... -o OUT``: the default command (``sketchify INPUT... -o OUT``)."""
    p = sub.add_parser("sketch", help="sketch photos into PNG/JPEG/TIFF/WebP or SVG (the default command)",
                       description=cmd_sketch.__doc__)
    sketch_arguments(p).set_defaults(func=cmd_sketch)


def add_demo(sub) -> None:
    """``demo [-o DIR] [--photo NAME]``."""
    p = sub.add_parser("demo", help="sketch a bundled sample photo in every style, with a gallery",
                       description=cmd_demo.__doc__)
    p.add_argument("-o", "--output", default="sketchify-demo", help="output folder (default sketchify-demo)")
    p.add_argument("--photo", default="astronaut",
                   help="scikit-image sample: astronaut, chelsea, coffee, rocket, camera, immunohistochemistry")
    p.set_defaults(func=cmd_demo)


def add_styles(sub) -> None:
    """``styles [--params]``."""
    p = sub.add_parser("styles", help="list the style presets", description=cmd_styles.__doc__)
    p.add_argument("--params", action="store_true", help="also print every parameter, its default and range")
    p.set_defaults(func=cmd_styles)


def add_trace(sub) -> None:
    """``trace DRAWING... -o OUT.svg``: the tracer's options and the paper."""
    p = sub.add_parser("trace", help="vectorize existing line art into SVG strokes", description=cmd_trace.__doc__)
    p.add_argument("inputs", nargs="+", metavar="DRAWING", help="line drawings (files or folders)")
    p.add_argument("-o", "--output", required=True, help="an .svg file (one input), or a folder")
    p.add_argument("--threshold", default="otsu", help="ink threshold: 'otsu' or a number in (0, 1)")
    p.add_argument("--max-side", type=int, default=None,
                   help=f"downscale so the longer side is at most N pixels (1..{MAX_SIDE_LIMIT})")
    p.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS, help="refuse larger images (>= 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    vector_options(p, "tracing and SVG")
    p.set_defaults(func=cmd_trace)


def add_paint(sub) -> None:
    """``paint PHOTO... -o painting.png|.svg``: the brush schedule, the painter network, texture, animation."""
    p = sub.add_parser("paint", help="paint photos with hundreds to thousands of brush strokes (needs torch)",
                       description="Paint a photo with coloured brush strokes: by default coarse to fine with the "
                                   "painter network (--method levels; e.g. --size 512 --strokes 2000), or "
                                   "Im2Painting's direct optimisation (--method optimize).")
    p.add_argument("inputs", nargs="+", metavar="PHOTO", help="photos (files or folders)")
    p.add_argument("-o", "--output", required=True, help="painting.png|.jpg|.svg (one input), or a folder")
    p.add_argument("--strokes", type=int, default=300, help="most strokes (1..10000; default 300)")
    p.add_argument("--method", default=None, choices=["levels", "network", "optimize"],
                   help="levels (default): the painter network coarse to fine, finer strokes only where the "
                        "detail is, then a short fine-tune; network: its strokes in one pass, then a fine-tune "
                        "(the default with --painter); optimize: Im2Painting's direct optimisation, the "
                        "economical 300-stroke mode (about 10x the time)")
    p.add_argument("--brush", "--style", dest="brush", default=None,
                   choices=["smooth", "medium", "coarse", "short", "thin", "short-thin", "noisy"],
                   help="brush schedule of the optimisation (abstraction; default coarse for levels, medium "
                        "otherwise); --style is its old name")
    p.add_argument("--size", type=int, default=128, help="canvas, longer side (px, 8..1024; default 128)")
    p.add_argument("--steps", type=int, default=300, help="--method optimize: optimisation steps (0..100000)")
    p.add_argument("--finetune-steps", type=int, default=None,
                   help="levels: fine-tune steps of each level at its resolution (default 50 at --size <= 128, "
                        "30 to 512, else 20); network: of its strokes (default 100)")
    p.add_argument("--width", type=int, default=512,
                   help=f"output width (px, 8..{MAX_SIDE_LIMIT}); height keeps the aspect")
    p.add_argument("--format", default="png", choices=["png", "jpg", "svg"], help="format when writing a folder")
    p.add_argument("--perceptual", default="none", choices=["none", "vgg16"], help="extra perceptual loss")
    p.add_argument("--vgg-weights", default=None, help="torchvision VGG16 state dict for --perceptual vgg16")
    p.add_argument("--painter", default=None,
                   help="painter network of 'sketchify train-painter', or 'default' (the shipped one, which "
                        "--method levels uses when none is given)")
    p.add_argument("--painter-colours", default="solve", choices=["solve", "network"],
                   help="with --painter: the least-squares colours of the network's stroke shapes (solve, "
                        "default; a bounded least-squares solve, no rendering) or the colours it predicts (network)")
    p.add_argument("--texture", default="none", choices=["none", "oil", "impasto", "knife"],
                   help="paint texture mapped onto every stroke by a thin-plate spline (raster output; "
                        "default none: flat strokes)")
    p.add_argument("--texture-file", default=None, metavar="IMAGE",
                   help="your own texture bitmap (8..4096 px a side; columns along the stroke, alpha optional)")
    p.add_argument("--texture-strength", type=float, default=1.0, help="0 = flat .. 1 = full texture (default 1)")
    p.add_argument("--animation", default=None, help="also write the painting process as this .gif")
    p.add_argument("--frames-every", type=int, default=None,
                   help="animation: a frame every N strokes (>= 1; default: about 30 frames, fewer where the "
                        "frames would not fit in memory)")
    p.add_argument("--relocate-every", type=int, default=25,
                   help="re-seed strokes that barely show every N steps where the error is largest (0: never)")
    p.add_argument("--seed", type=int, default=0, help="random seed (0..2**63-1)")
    p.add_argument("--max-side", type=int, default=None, help=f"downscale photos first (1..{MAX_SIDE_LIMIT})")
    p.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS, help="refuse larger images (>= 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_paint)


def add_batch(sub) -> None:
    """``batch INPUT... -o OUT/``: the style, the Dask cluster, painting and the vector options."""
    p = sub.add_parser("batch", help="sketch a photo library on Dask: resumable, parallel, on a cluster "
                                     "(needs the batch extra)", description=cmd_batch.__doc__)
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="image files or folders (recursively)")
    p.add_argument("-o", "--output", required=True, help="output folder (holds the manifest)")
    p.add_argument("-s", "--style", default=None, help="style preset (see 'sketchify styles'); default: ink")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a style parameter (repeatable)")
    p.add_argument("--format", default="png", choices=["png", "jpg", "tif", "webp"], help="raster format (default png)")
    p.add_argument("--svg", action="store_true", help="write SVG line art (the vector options below apply)")
    p.add_argument("--max-side", type=max_side_arg, default=DEFAULT_MAX_SIDE, metavar="N",
                   help=f"work at most N pixels on the longer side (1..{MAX_SIDE_LIMIT}; default "
                        f"{DEFAULT_MAX_SIDE}; 'full': the photo's own size)")
    p.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS, help="refuse larger images (>= 1)")
    g = p.add_argument_group("Dask")
    g.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="an existing Dask scheduler (tcp://HOST:PORT); default: a local cluster")
    g.add_argument("--workers", type=int, default=None, help="local cluster: worker processes (default: one per core)")
    g.add_argument("--threads-per-worker", type=int, default=1, help="threads per worker (default 1)")
    g.add_argument("--memory-limit", default=None, metavar="SIZE",
                   help="local cluster: memory per worker, e.g. 2GB (default auto: the machine's memory / workers)")
    g.add_argument("--retries", type=int, default=2,
                   help="retries after an unexpected error, and worker deaths a task may cause (default 2)")
    g.add_argument("--task-timeout", type=float, default=None, metavar="S",
                   help="seconds one photo may take; over it the photo fails and its worker restarts")
    g.add_argument("--dashboard", action="store_true", help="start and print the Dask dashboard link")
    g = p.add_argument_group("painting (--paint; needs torch)")
    g.add_argument("--paint", action="store_true", help="paint with brush strokes instead of sketching")
    g.add_argument("--strokes", type=int, default=300, help="strokes per painting (1..10000)")
    g.add_argument("--steps", type=int, default=300, help="optimisation steps (0..100000)")
    g.add_argument("--width", type=int, default=512, help="painting width (px)")
    g.add_argument("--seed", type=int, default=0, help="random seed")
    vector_options(p, "vector output (--svg)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_batch)


def add_raw_commands(sub) -> None:
    """``compare``, ``train``, ``train-painter`` and ``serve``: named here (for the list of
    commands), parsed by the command itself (``raw``: every argument after the name goes to it)."""
    # train and train-painter build their flags from their config dataclasses (which import
    # torch): their own parsers print the full option list for 'sketchify train --help'
    for name, fn, text in (("compare", None, "methods side by side, with ODS/OIS/AP or SSIM, into a report "
                                             "(the evaluation package; --help lists the options)"),
                           ("train", cmd_train, "train the Stage B translator (needs torch; --help lists the options)"),
                           ("train-painter", cmd_train_painter,
                            "train the feed-forward painter network (needs torch; --help lists the options)"),
                           ("serve", None, "a local web page to sketch, trace and paint (needs the web extra; "
                                           "--help lists the options)")):
        p = sub.add_parser(name, help=text, add_help=False)
        p.add_argument("args", nargs=argparse.REMAINDER)
        p.set_defaults(func=fn, raw=True)


#: the subcommands' builders, in the order ``sketchify --help`` lists them
BUILDERS = (add_sketch, add_demo, add_styles, add_trace, add_paint, add_batch, add_raw_commands)
