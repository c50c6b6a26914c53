"""The ``sketchify`` command line: a thin layer over the public API.

    sketchify INPUT... -o OUT [--style NAME] [--max-side N] [--set KEY=VALUE ...]
    sketchify demo [-o DIR]
    sketchify styles
    sketchify trace DRAWING... -o OUT.svg
    sketchify train --bsds ROOT --cufs ROOT --synth DIR --out RUN_DIR [--steps N ...]
    sketchify compare PHOTOS... [--methods ...] [--bsds ROOT --split val | --gt DIR | --pairs DIR
                      | --cufs ROOT] -o REPORT_DIR
    sketchify paint PHOTO... -o painting.png|.svg [--strokes 300 --style medium --animation a.gif]
    sketchify batch INPUT... -o OUT/ [--style S] [--svg | --paint] [--workers N | --scheduler ADDR]
    sketchify train-painter --photos DIR --out RUN_DIR [--strokes 300 --decoder fc|lstm|grid --loss-size 64 ...]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import __version__
from sketchcore.errors import SketchifyError
from sketchcore.io import DEFAULT_MAX_PIXELS, IMAGE_EXTENSIONS
from ._styles import parse_overrides

SUBCOMMANDS = ("sketch", "demo", "styles", "trace", "compare", "paint", "batch", "train", "train-painter", "serve")
#: file-name endings that make ``-o`` a single output file (anything else is a folder)
SKETCH_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".webp", ".bmp", ".svg")
TRACE_SUFFIXES = (".svg",)
PAINT_SUFFIXES = (".png", ".jpg", ".jpeg", ".svg")
#: the largest --max-side / --width accepted (longer side, px)
MAX_SIDE_LIMIT = 16384


class UsageError(SketchifyError):
    """A bad option or path, found before any work (exit status 2)."""


def _parse_overrides(items) -> dict:
    try:
        return parse_overrides(items)
    except ValueError as e:
        raise UsageError(str(e)) from None


def check_number(flag: str, value, *, lo=None, hi=None, lo_open=False, integer=False, allow_none=True):
    """Range check of one option, before any work: raises :class:`UsageError` naming ``flag``."""
    import math

    if value is None:
        if allow_none:
            return None
        raise UsageError(f"{flag} is required")
    if isinstance(value, bool) or (integer and int(value) != value):
        raise UsageError(f"{flag} must be an integer, got {value!r}")
    v = float(value)
    lo_s = "" if lo is None else (f"> {lo}" if lo_open else f">= {lo}")
    hi_s = "" if hi is None else f"<= {hi}"
    rng = " and ".join(x for x in (lo_s, hi_s) if x)
    if (not math.isfinite(v) or (lo is not None and (v <= lo if lo_open else v < lo))
            or (hi is not None and v > hi)):
        raise UsageError(f"{flag} must be a finite number {rng}, got {value!r}")
    return value


def expand_inputs(inputs) -> list[Path]:
    """Files and folders (their images, sorted) -> files. An existing folder without images
    is a usage error; a missing file stays in the list (it fails on its own, and the batch
    goes on)."""
    files: list[Path] = []
    for s in inputs:
        p = Path(s)
        if p.is_dir():
            found = sorted(q for q in p.iterdir() if q.suffix.lower() in IMAGE_EXTENSIONS and q.is_file())
            if not found:
                raise UsageError(f"no images in folder {str(p)!r} (looked for {', '.join(IMAGE_EXTENSIONS)})")
            files.extend(found)
        else:
            files.append(p)
    if not files:
        raise UsageError("no input images")
    return files


class OutputPlan:
    """Where each input's outputs go, decided (and checked) before any work.

    ``-o`` names one file when it ends in one of ``suffixes`` (then there must be exactly one
    input file); otherwise a folder (created only once there is something to write). Two inputs
    that would write the same file (``a.png`` and ``a.jpg`` into one folder; ``a`` with
    ``--save-ink`` and ``a_ink``) get their source extension in the name (``a_png.png``,
    ``a_jpg.png``); an output that is one of the inputs is refused.
    """

    def __init__(self, inputs, output: str, *, fmt: str, suffixes, extras=(), kind="output"):
        if output in ("-", ""):
            raise UsageError("-o: writing to standard output is not supported; give a file or a folder")
        self.files = expand_inputs(inputs)
        out = Path(output)
        self.out = out
        self.single = out.suffix.lower() in suffixes and not out.is_dir()
        if self.single:
            if len(self.files) != 1 or Path(inputs[0]).is_dir():
                raise UsageError(f"-o {output} names one {kind} file, but there are {len(self.files)} "
                                 "inputs: give a folder")
            if out.exists() and not out.is_file():
                raise UsageError(f"-o {output} exists and is not a regular file")
            parent = out.parent
            while not parent.exists() and parent != parent.parent:
                parent = parent.parent
            if parent.exists() and not parent.is_dir():
                raise UsageError(f"-o {output}: {str(parent)!r} is a file, not a folder")
            self.targets = [out]
        else:
            if out.suffix and not out.exists():
                raise UsageError(f"-o {output}: unknown output type {out.suffix!r}; use a file ending in "
                                 f"{', '.join(suffixes)}, or a folder name without an extension")
            if out.exists() and not out.is_dir():
                if not out.is_file():
                    raise UsageError(f"-o {output} exists and is neither a regular file nor a folder")
                if len(self.files) == 1:
                    raise UsageError(f"-o {output} is an existing file without a known extension: name the "
                                     f"output with one of {', '.join(suffixes)}, or give a folder")
                raise UsageError(f"-o {output} exists and is not a folder; with several inputs (or a "
                                 "folder input) -o must name a folder")
            parent = out
            while not parent.exists() and parent != parent.parent:
                parent = parent.parent
            if not parent.is_dir():
                raise UsageError(f"-o {output}: {str(parent)!r} is a file, not a folder")
            names = [f.stem for f in self.files]
            self.targets = self._unique(names, fmt, extras)
        ins = {self._key(f) for f in self.files if f.exists()}
        for t in self.all_targets(extras):
            if self._key(t) in ins:
                raise UsageError(f"-o: {str(t)!r} is one of the inputs; refusing to overwrite it")
        self.extras = extras

    @staticmethod
    def _key(p: Path) -> str:
        return os.path.normcase(os.path.realpath(p))

    def _unique(self, names, fmt, extras) -> list[Path]:
        def outs(stem):
            return [f"{stem}.{fmt}"] + [f"{stem}{e}" for e in extras]

        counts: dict[str, int] = {}
        for n in names:
            for o in outs(n):
                counts[o.lower()] = counts.get(o.lower(), 0) + 1
        stems = []
        for f, n in zip(self.files, names):
            if any(counts[o.lower()] > 1 for o in outs(n)):
                n = f"{f.stem}_{f.suffix.lstrip('.').lower()}" if f.suffix else f"{f.stem}_"
            stems.append(n)
        seen: dict[str, Path] = {}
        for f, n in zip(self.files, stems):
            for o in outs(n):
                if o.lower() in seen:
                    raise UsageError(f"inputs {str(seen[o.lower()])!r} and {str(f)!r} would both write "
                                     f"{str(self.out / o)!r}; rename one or use two runs")
                seen[o.lower()] = f
        return [self.out / f"{n}.{fmt}" for n in stems]

    def all_targets(self, extras=()) -> list[Path]:
        out = list(self.targets)
        for t in self.targets:
            out += [t.with_name(f"{t.stem}{e}") for e in extras]
        return out

    def prepare(self) -> None:
        """Create the output folder (or the file's parent) once some input exists."""
        folder = self.out.parent if self.single else self.out
        if not any(f.is_file() for f in self.files):
            return
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"cannot create output folder {str(folder)!r}: {exc.strerror or exc}") from exc
        if not os.access(folder, os.W_OK):
            raise UsageError(f"output folder {str(folder)!r} is not writable")


def check_paths(a, flags) -> None:
    """Every path-like option of ``flags`` (``{"--painter": "painter", ...}``) and every input:
    an empty string is refused before any work (``Path("")`` is ``.``, the current folder), as
    is a NUL byte (no file can have it)."""
    for flag, attr in flags.items():
        v = getattr(a, attr, None)
        if v is None:
            continue
        if not str(v).strip():
            raise UsageError(f"{flag} is empty; give a path")
        if "\x00" in str(v):
            raise UsageError(f"{flag} {str(v)!r}: a path cannot hold a NUL byte")
    for s in getattr(a, "inputs", None) or ():
        if not str(s).strip():
            raise UsageError("an input is an empty string; give a file or a folder")
        if "\x00" in str(s):
            raise UsageError(f"input {str(s)!r}: a path cannot hold a NUL byte")


def _check_model_overrides(style: str, overrides: dict) -> None:
    """A checkpoint named with ``--set model=PATH`` / ``--set edges=PATH`` is checked (a readable
    file of the right kind) whether or not the style's other settings would load it."""
    from ._styles import STYLES, check_model_path

    st = STYLES.get(style)
    if st is None:
        return
    for key, value in overrides.items():
        rng = st.ranges.get(key)
        if rng is None or rng.kind != "model" or value is None:
            continue
        if isinstance(value, str) and not value.strip():
            raise UsageError(f"--set {key}= is empty; give the path of a checkpoint file (leave the option out "
                             "for the shipped model)")
        try:
            check_model_path(key, value)
        except ValueError as e:
            raise UsageError(f"--set {e}") from None
        if _torch_missing():
            continue  # the style's own check says torch is needed
        import gan

        try:
            if key == "edges":
                gan.cached_edge_detector(value)
            else:
                gan.cached_translator(value)
        except (gan.CheckpointError, ValueError, OSError, RuntimeError) as e:
            raise UsageError(f"--set {key}={str(value)!r}: {e}") from None


def _check_common(a) -> None:
    """--max-side / --max-pixels of any command."""
    if getattr(a, "max_side", None) is not None:
        check_number("--max-side", a.max_side, lo=1, hi=MAX_SIDE_LIMIT, integer=True)
    if getattr(a, "max_pixels", None) is not None:
        check_number("--max-pixels", a.max_pixels, lo=1, integer=True)


def _sketch_parser(ap: argparse.ArgumentParser) -> argparse.ArgumentParser:
    ap.add_argument("inputs", nargs="+", metavar="INPUT", help="image files or folders")
    ap.add_argument("-o", "--output", required=True,
                    help="output file (one input; .png .jpg .tif .webp .bmp or .svg) or folder")
    ap.add_argument("-s", "--style", default=None,
                    help="style preset (see 'sketchify styles'); default: ink")
    ap.add_argument("--max-side", type=int, default=None,
                    help=f"downscale so the longer side is at most N pixels (1..{MAX_SIDE_LIMIT})")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a style parameter, e.g. --set sigma_c=1.5 (repeatable; ranges: "
                         "'sketchify styles --params')")
    ap.add_argument("--format", default="png", choices=["png", "jpg", "tif", "webp", "svg"],
                    help="file format when writing into a folder (default png)")
    _vector_options(ap, "vector output (an .svg output, or --format svg)")
    ap.add_argument("--save-ink", action="store_true",
                    help="also write the ink map (white = ink) as <name>_ink.png")
    ap.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS,
                    help=f"refuse larger images (>= 1; default {DEFAULT_MAX_PIXELS:,})")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return ap


def _vector_options(ap, title: str) -> None:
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
                   help="hatching at fixed angles, or along the edge tangent flow")
    g.add_argument("--layers", default=None, metavar="NAMES",
                   help="Inkscape/vpype layers to write: 'all', 'one', or names among outlines, detail, "
                        "hatching, comma-separated (default: all with --paper, else one)")


def _trace_options(a, **change) -> "TraceOptions":
    """The tracing options of the command line (one record, as the API and the batch take it)."""
    from ._options import TraceOptions

    kw = dict(detail=a.detail, min_length=a.min_length, tolerance=a.tolerance, lam_len=a.lam_len,
              lam_curv=a.lam_curv, lam_count=a.lam_count, refine_steps=a.refine_steps, hatching=a.hatching,
              hatch_spacing=a.hatch_spacing, hatch_direction=a.hatch_direction)
    return TraceOptions(**{**kw, **change})


def _paper_options(a) -> "PaperOptions":
    """The paper and pen of the command line (the SVG's layout; the hatching is spaced for the
    pen in pen mode)."""
    from ._options import PaperOptions

    return PaperOptions(paper=a.paper, margin_mm=a.margin_mm, pen_width_mm=a.pen_width,
                        stroke_width=a.stroke_width, width_mode=a.width_mode, layers=a.layers)


def _check_vector_args(a) -> None:
    from vectorize import PAPER_SIZES_MM

    if a.paper is not None and a.paper.lower() not in PAPER_SIZES_MM:
        raise UsageError(f"--paper must be one of {', '.join(PAPER_SIZES_MM)}, got {a.paper!r}")
    check_number("--min-length", a.min_length, lo=0, hi=10000)
    check_number("--tolerance", a.tolerance, lo=0, hi=100, lo_open=True)
    for flag in ("lam_len", "lam_curv", "lam_count"):
        check_number("--" + flag.replace("_", "-"), getattr(a, flag), lo=0, hi=1000)
    check_number("--refine-steps", a.refine_steps, lo=0, hi=1000, integer=True)
    check_number("--margin-mm", a.margin_mm, lo=0, hi=100)
    check_number("--stroke-width", a.stroke_width, lo=0, hi=1000, lo_open=True)
    check_number("--pen-width", a.pen_width, lo=0, hi=20, lo_open=True)
    check_number("--hatch-spacing", a.hatch_spacing, lo=0.5, hi=1000)
    if a.pen_width is not None and a.stroke_width is not None:
        raise UsageError("give --pen-width (mm, one pen) or --stroke-width (px), not both")
    if a.width_mode == "variable" and a.pen_width is not None:
        raise UsageError("--pen-width needs --width-mode pen")
    if a.width_mode == "pen" and a.stroke_width is not None:
        raise UsageError("--stroke-width needs --width-mode variable (use --pen-width MM for a pen)")
    if a.layers is not None:
        from vectorize import parse_layers

        try:
            got = parse_layers(a.layers)
        except ValueError as e:
            raise UsageError(f"--layers: {e}") from None
        if isinstance(got, tuple) and not got or not (got is None or isinstance(got, (str, tuple))):
            raise UsageError(f"--layers names no layer, got {a.layers!r}: give 'all', 'one', or names among "
                             "outlines, detail, hatching, comma-separated")


#: the layer id of hatching strokes (vectorize's LAYER_NAMES)
_HATCHING_LAYER = 3


def _check_hatching_layer(a, style: str | None) -> None:
    """``--layers`` that names hatching, for a drawing that has none (a line style, or
    ``--hatching off``; ``trace`` without ``--hatching on``), is refused: the SVG would hold
    nothing (or not what was asked for) without a word."""
    if a.layers is None:
        return
    from vectorize import parse_layers

    got = parse_layers(a.layers)
    if not isinstance(got, tuple) or _HATCHING_LAYER not in got or a.layers.strip().lower() == "all":
        return
    if style is None:  # trace
        if a.hatching == "on":
            return
        raise UsageError(f"--layers {a.layers}: a traced drawing has no hatching layer without --hatching on "
                         "(its filled areas become hatching)")
    from ._vector import HATCH_STYLES

    if a.hatching == "on" or (a.hatching == "auto" and style in HATCH_STYLES):
        return
    why = "with --hatching off" if a.hatching == "off" else "(a line style)"
    raise UsageError(f"--layers {a.layers}: style {style!r} draws no hatching {why}; hatching comes with "
                     f"{', '.join(HATCH_STYLES)} (or --hatching on); drop hatching from --layers or pick "
                     "such a style")


def _style_args(a) -> dict:
    """The default style when none is given, the --set overrides, and every size and vector
    option checked: what sketch and batch check before any work."""
    if a.style is None:
        from ._styles import default_style

        a.style = default_style()
    overrides = _parse_overrides(a.overrides)
    _check_common(a)
    _check_vector_args(a)
    if (a.svg if hasattr(a, "svg") else _wants_svg(a)):  # batch --svg, or an SVG sketch
        _check_hatching_layer(a, a.style)
    _check_model_overrides(a.style, overrides)
    return overrides


def _wants_svg(a) -> bool:
    """Whether a sketch command writes SVG (an .svg output, or --format svg into a folder)."""
    return Path(a.output).suffix.lower() == ".svg" or getattr(a, "format", None) == "svg"


def _fail(prog: str, exc) -> int:
    print(f"{prog}: error: {exc}", file=sys.stderr)
    return 2


def _report_failures(prog: str, failures, n_files: int) -> int:
    """List every failed input on stderr; the exit status of a batch."""
    if not failures:
        return 0
    print(f"{prog}: {len(failures)} of {n_files} input(s) failed:", file=sys.stderr)
    for f, msg in failures:
        print(f"  {f}: {msg}", file=sys.stderr)
    return 1


def _torch_missing() -> str | None:
    """None when torch imports, else the one-line reason with the extra to install."""
    try:
        import torch  # noqa: F401
    except ImportError:
        return "needs PyTorch, which is not installed: pip install 'sketchify[torch]'"
    return None


_BATCH_ERRORS = (SketchifyError, ValueError, TypeError, OSError, MemoryError)


def _frames_note(files_warned: list) -> None:
    for msg in dict.fromkeys(files_warned):
        print(f"note: {msg}", file=sys.stderr)


def _load_noting(load, f, notes, **kw):
    """load_image with its multi-frame warning turned into a one-line note."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        img = load(f, **kw)
    for w in caught:
        if issubclass(w.category, UserWarning):
            notes.append(str(w.message))
    return img


def _run_batch(prog: str, plan: "OutputPlan", work, *, desc: str, quiet: bool, noun: str = "") -> int:
    """Run ``work(file, target, notes) -> message`` for every input: a failing file is
    reported and the batch goes on; the exit status is 1 if any failed. ``noun`` (e.g.
    "sketch(es)") adds a closing "wrote N ... to FOLDER/" line for folder outputs."""
    from tqdm import tqdm

    failures: list[tuple[Path, str]] = []
    notes: list[str] = []
    pairs = list(zip(plan.files, plan.targets))
    import warnings

    for f, target in tqdm(pairs, desc=desc, unit="img", disable=quiet or len(pairs) < 2, file=sys.stderr):
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", UserWarning)
                msg = work(f, target, notes)
        except _BATCH_ERRORS as exc:
            failures.append((f, str(exc) or type(exc).__name__))
            continue
        finally:  # a library's warning becomes one "note:" line, not a source path and line number
            notes.extend(str(w.message) for w in caught if issubclass(w.category, UserWarning))
        if msg and not quiet:
            print(msg)
    _frames_note(notes)
    if noun and not plan.single and not quiet:
        print(f"wrote {len(pairs) - len(failures)} {noun} to {plan.out}/")
    return _report_failures(prog, failures, len(pairs))


def cmd_sketch(a) -> int:
    """Sketch photos (raster, or SVG by the output's extension / --format svg)."""
    from ._api import sketch
    from sketchcore.io import load_image, save_image
    from ._styles import get_style

    prog = "sketchify"
    try:
        check_paths(a, {"-o": "output"})
        overrides = _style_args(a)
        get_style(a.style).ready(overrides)  # every parameter checked, the model loaded: before any work
        plan = OutputPlan(a.inputs, a.output, fmt=a.format, suffixes=SKETCH_SUFFIXES,
                          extras=("_ink.png",) if a.save_ink else ())
        plan.prepare()
    except (ValueError, TypeError, SketchifyError) as exc:
        return _fail(prog, exc)
    protect = [f for f in plan.files if f.exists()]

    def work(f, target, notes):
        # max_side shrinks the decode itself; stage: the style's memory is checked from the header
        img = _load_noting(load_image, f, notes, max_pixels=a.max_pixels, max_side=a.max_side, stage=a.style)
        if target.suffix.lower() == ".svg":
            from ._vector import save_svg, vectorize

            # the style's parameters apart from the tracer's options (both have a min_length)
            paper = _paper_options(a)
            strokes, ink = vectorize(img, style=a.style, max_side=a.max_side, options=_trace_options(a),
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

    return _run_batch(prog, plan, work, desc=f"sketch [{a.style}]", quiet=a.quiet, noun="sketch(es)")


def cmd_styles(a) -> int:
    """List the style presets (with --params, every parameter, its default and range)."""
    from ._styles import STYLES, default_style

    default = default_style()
    missing = _torch_missing()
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


def _demo_folder(output: str) -> None:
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
    missing = _torch_missing()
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
        _demo_folder(a.output)
        paths = run_demo(a.output, photo=a.photo, styles=styles)
    except (SketchifyError, ValueError) as exc:
        return _fail(prog, exc)
    except OSError as exc:  # the folder filled up or went away while the demo wrote it
        return _fail(prog, f"cannot write into -o {a.output}: {exc.strerror or exc}")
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
        _check_common(a)
        _check_vector_args(a)
        _check_hatching_layer(a, None)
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
        return _fail(prog, exc)
    protect = [f for f in plan.files if f.exists()]

    def work(f, target, notes):
        img = _load_noting(load_image, f, notes, mode="gray", max_pixels=a.max_pixels, max_side=a.max_side,
                           stage="trace")
        strokes, ink = trace(img, threshold=thr, **_trace_options(a, refine_steps=a.refine_steps or 0).kwargs())
        rep = save_svg(target, strokes, ink.shape[1], ink.shape[0], protect=protect,
                       **_paper_options(a).svg_kwargs())
        return (f"wrote {target}: {rep['paths']} paths, {rep['segments']} segments, {rep['bytes']} bytes, "
                f"pen-up travel {rep['travel_before']:.0f} -> {rep['travel_after']:.0f} px")

    return _run_batch(prog, plan, work, desc="trace", quiet=a.quiet)


def cmd_train(argv) -> int:
    """Train the Stage B translator (every TrainConfig field is a flag; see gan._train)."""
    prog = "sketchify train"
    missing = _torch_missing()
    if missing:
        return _fail(prog, missing)
    from gan import config_from_args, train

    cfg = config_from_args(argv)
    try:
        res = train(cfg)
    except (FileNotFoundError, ValueError, OSError) as exc:
        return _fail(prog, exc)
    print(json.dumps(res, indent=2))
    print(f"model: {Path(cfg.out) / 'model.pt'} (use it with --style learned --set model=PATH)")
    return 0


def cmd_paint(a) -> int:
    """Paint photos with a few hundred brush strokes (raster or SVG by extension)."""
    prog = "sketchify paint"
    missing = _torch_missing()
    if missing:
        return _fail(prog, f"painting {missing}")
    from sketchcore.io import load_image
    from ._paint import paint, save_painting

    try:
        from painting import PaintParams, check_render_size

        check_paths(a, {"-o": "output", "--painter": "painter", "--vgg-weights": "vgg_weights",
                        "--texture-file": "texture_file", "--animation": "animation"})
        check_number("--strokes", a.strokes, lo=1, hi=10000, integer=True)
        check_number("--size", a.size, lo=8, hi=1024, integer=True)
        check_number("--steps", a.steps, lo=0, hi=100000, integer=True)
        check_number("--width", a.width, lo=8, hi=MAX_SIDE_LIMIT, integer=True)
        check_render_size(a.width, aspect=1.0)
        check_number("--frames-every", a.frames_every, lo=1, integer=True)
        check_number("--relocate-every", a.relocate_every, lo=0, integer=True)
        check_number("--seed", a.seed, lo=0, hi=2**63 - 1, integer=True)
        _check_common(a)
        PaintParams(strokes=a.strokes, brush=a.brush, size=a.size, steps=a.steps, relocate_every=a.relocate_every)
        if a.vgg_weights is not None and a.perceptual != "vgg16":
            raise UsageError(f"--vgg-weights {a.vgg_weights}: the VGG16 weights are for --perceptual vgg16")
        if a.perceptual == "vgg16":
            from gan import load_vgg16

            load_vgg16(a.vgg_weights)
        if a.painter is not None:
            from gan import cached_painter

            from sketchify._paint import resolve_painter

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
    except (ValueError, FileNotFoundError, ImportError, SketchifyError) as exc:
        return _fail(prog, exc)
    protect = [f for f in plan.files if f.exists()]
    quiet_bar = a.quiet or len(plan.files) != 1

    def work(f, target, notes):
        img = _load_noting(load_image, f, notes, max_pixels=a.max_pixels, max_side=a.max_side)
        check_render_size(a.width, aspect=img.shape[0] / img.shape[1])  # before the work
        p = paint(img, strokes=a.strokes, brush=a.brush, size=a.size, steps=a.steps, perceptual=a.perceptual,
                  vgg_weights=a.vgg_weights, painter=a.painter, seed=a.seed, relocate_every=a.relocate_every,
                  progress=not quiet_bar, painter_colours=a.painter_colours, render_width=a.width)
        anim = None
        if a.animation:
            anim = Path(a.animation) if plan.single else plan.out / f"{target.stem}.gif"
        save_painting(target, p, width=a.width, protect=protect, animation=anim, frames_every=a.frames_every,
                      texture=texture, texture_strength=a.texture_strength)
        return (f"wrote {target}: {len(p.strokes)} strokes, L1 {p.info['l1']:.4f} at "
                f"{p.info['width']}x{p.info['height']}, {p.info['seconds']:.1f} s")

    return _run_batch(prog, plan, work, desc="paint", quiet=a.quiet)


_MEMORY_RE = r"(?i)\s*(auto|\d+(\.\d+)?\s*(b|kb|kib|mb|mib|gb|gib|tb|tib)?)\s*"


def cmd_batch(a) -> int:
    """Sketch a photo library on Dask distributed: resumable (a manifest in OUT), exactly-once
    output names (a.png -> a_png.png, a.jpg -> a_jpg.png, folders mirrored recursively), a bad
    photo or a dead worker does not stop the job. Exit status 1 when any input failed."""
    import re

    from ._batch import batch

    prog = "sketchify batch"
    try:
        check_paths(a, {"-o": "output", "--scheduler": "scheduler"})
        overrides = _style_args(a)
        check_number("--workers", a.workers, lo=1, hi=4096, integer=True)
        check_number("--threads-per-worker", a.threads_per_worker, lo=1, hi=1024, integer=True)
        check_number("--retries", a.retries, lo=0, hi=100, integer=True)
        check_number("--task-timeout", a.task_timeout, lo=0, lo_open=True, hi=1e7)
        if a.memory_limit is not None and not re.fullmatch(_MEMORY_RE, a.memory_limit):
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
            missing = _torch_missing()
            if missing:
                raise UsageError(f"--paint {missing}")
            check_number("--strokes", a.strokes, lo=1, hi=10000, integer=True)
            check_number("--steps", a.steps, lo=0, hi=100000, integer=True)
            check_number("--width", a.width, lo=8, hi=MAX_SIDE_LIMIT, integer=True)
            check_number("--seed", a.seed, lo=0, hi=2**63 - 1, integer=True)
        report = batch(a.inputs, a.output, style=a.style, kind=kind, fmt=a.format, overrides=overrides,
                       max_side=a.max_side, max_pixels=a.max_pixels,
                       options=_trace_options(a), paper=_paper_options(a),
                       paint=dict(strokes=a.strokes, steps=a.steps, seed=a.seed, width=a.width),
                       scheduler=a.scheduler, workers=a.workers, threads_per_worker=a.threads_per_worker,
                       memory_limit=a.memory_limit or "auto", retries=a.retries, task_timeout=a.task_timeout,
                       progress=not a.quiet, dashboard=a.dashboard)
    except (ValueError, TypeError, OSError, SketchifyError) as exc:
        return _fail(prog, exc)
    if not a.quiet:
        print(f"{prog}: {report.summary()}; manifest in {report.out}/.sketchify-batch/")
    return _report_failures(prog, report.failed, report.total)


def cmd_train_painter(argv) -> int:
    """Train the feed-forward painter network (no stroke supervision)."""
    prog = "sketchify train-painter"
    missing = _torch_missing()
    if missing:
        return _fail(prog, missing)
    from gan import PainterConfig, train_painter

    ap = argparse.ArgumentParser(prog=prog, description=cmd_train_painter.__doc__)
    add_dataclass_flags(ap, PainterConfig)
    a = ap.parse_args(argv)
    try:
        cfg = PainterConfig(**vars(a))
    except ValueError as exc:
        return _fail(prog, exc)
    try:
        res = train_painter(cfg)
    except (FileNotFoundError, ValueError, OSError) as exc:
        return _fail(prog, exc)
    print(json.dumps(res))
    return 0


def add_dataclass_flags(ap: argparse.ArgumentParser, cls) -> None:
    """One ``--flag`` per dataclass field, with its help from ``cls.FIELD_HELP`` and its default."""
    import dataclasses

    helps = getattr(cls, "FIELD_HELP", {})
    for f in dataclasses.fields(cls):
        t = str(f.type)
        if t in ("bool", "<class 'bool'>"):
            typ, meta = (lambda s: s.lower() in ("1", "true", "yes", "on")), "BOOL"
        elif t.startswith("int") or t == "<class 'int'>":
            typ, meta = int, "N"
        elif t.startswith("float") or t == "<class 'float'>":
            typ, meta = float, "X"
        else:
            typ, meta = str, "TEXT"
        h = helps.get(f.name, f.name.replace("_", " "))
        ap.add_argument("--" + f.name.replace("_", "-"), type=typ, default=f.default, metavar=meta,
                        help=f"{h} (default: {f.default!r})")


def build_parser() -> argparse.ArgumentParser:
    """The whole command line: ``sketchify [sketch] INPUT... -o OUT`` and its subcommands."""
    ap = argparse.ArgumentParser(
        prog="sketchify",
        description="Turn photos into pencil and ink sketches, SVG line art and paintings. "
                    "'sketchify INPUT... -o OUT' is short for 'sketchify sketch INPUT... -o OUT'.")
    ap.add_argument("--version", action="version", version=f"sketchify {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    p = sub.add_parser("sketch", help="sketch photos into PNG/JPEG/TIFF/WebP or SVG (the default command)",
                       description=cmd_sketch.__doc__)
    _sketch_parser(p).set_defaults(func=cmd_sketch)
    p = sub.add_parser("demo", help="sketch a bundled sample photo in every style, with a gallery",
                       description=cmd_demo.__doc__)
    p.add_argument("-o", "--output", default="sketchify-demo", help="output folder (default sketchify-demo)")
    p.add_argument("--photo", default="astronaut",
                   help="scikit-image sample: astronaut, chelsea, coffee, rocket, camera, immunohistochemistry")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("styles", help="list the style presets", description=cmd_styles.__doc__)
    p.add_argument("--params", action="store_true", help="also print every parameter, its default and range")
    p.set_defaults(func=cmd_styles)
    p = sub.add_parser("trace", help="vectorize existing line art into SVG strokes", description=cmd_trace.__doc__)
    p.add_argument("inputs", nargs="+", metavar="DRAWING", help="line drawings (files or folders)")
    p.add_argument("-o", "--output", required=True, help="an .svg file (one input), or a folder")
    p.add_argument("--threshold", default="otsu", help="ink threshold: 'otsu' or a number in (0, 1)")
    p.add_argument("--max-side", type=int, default=None,
                   help=f"downscale so the longer side is at most N pixels (1..{MAX_SIDE_LIMIT})")
    p.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS, help="refuse larger images (>= 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    _vector_options(p, "tracing and SVG")
    p.set_defaults(func=cmd_trace)
    p = sub.add_parser("paint", help="paint photos with a few hundred brush strokes (needs torch)",
                       description="Paint a photo with a few hundred coloured brush strokes (Im2Painting).")
    p.add_argument("inputs", nargs="+", metavar="PHOTO", help="photos (files or folders)")
    p.add_argument("-o", "--output", required=True, help="painting.png|.jpg|.svg (one input), or a folder")
    p.add_argument("--strokes", type=int, default=300, help="number of strokes (1..10000)")
    p.add_argument("--brush", "--style", dest="brush", default="medium",
                   choices=["smooth", "medium", "coarse", "short", "thin", "short-thin", "noisy"],
                   help="brush schedule (abstraction; default medium); --style is its old name")
    p.add_argument("--size", type=int, default=128, help="optimisation canvas, longer side (px, 8..1024)")
    p.add_argument("--steps", type=int, default=300, help="optimisation steps (0..100000)")
    p.add_argument("--width", type=int, default=512,
                   help=f"output width (px, 8..{MAX_SIDE_LIMIT}); height keeps the aspect")
    p.add_argument("--format", default="png", choices=["png", "jpg", "svg"], help="format when writing a folder")
    p.add_argument("--perceptual", default="none", choices=["none", "vgg16"], help="extra perceptual loss")
    p.add_argument("--vgg-weights", default=None, help="torchvision VGG16 state dict for --perceptual vgg16")
    p.add_argument("--painter", default=None,
                   help="painter network of 'sketchify train-painter', or 'default' for the shipped one "
                        "(its strokes, then a 100-step fine-tune)")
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
    p.add_argument("--frames-every", type=int, default=10, help="animation: a frame every N strokes (>= 1)")
    p.add_argument("--relocate-every", type=int, default=25,
                   help="re-seed strokes that barely show every N steps where the error is largest (0: never)")
    p.add_argument("--seed", type=int, default=0, help="random seed (0..2**63-1)")
    p.add_argument("--max-side", type=int, default=None, help=f"downscale photos first (1..{MAX_SIDE_LIMIT})")
    p.add_argument("--max-pixels", type=int, default=DEFAULT_MAX_PIXELS, help="refuse larger images (>= 1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_paint)
    p = sub.add_parser("batch", help="sketch a photo library on Dask: resumable, parallel, on a cluster "
                                     "(needs the batch extra)", description=cmd_batch.__doc__)
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="image files or folders (recursively)")
    p.add_argument("-o", "--output", required=True, help="output folder (holds the manifest)")
    p.add_argument("-s", "--style", default=None, help="style preset (see 'sketchify styles'); default: ink")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a style parameter (repeatable)")
    p.add_argument("--format", default="png", choices=["png", "jpg", "tif", "webp"], help="raster format (default png)")
    p.add_argument("--svg", action="store_true", help="write SVG line art (the vector options below apply)")
    p.add_argument("--max-side", type=int, default=None,
                   help=f"downscale so the longer side is at most N pixels (1..{MAX_SIDE_LIMIT})")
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
    _vector_options(p, "vector output (--svg)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_batch)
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
    return ap


#: subcommands that live in packages above this one (the judge sits on top of the face), found
#: through the ``sketchify.commands`` entry points of the installed distribution
PLUGIN_COMMANDS = ("compare",)


def _run_plugin(name: str, argv) -> int:
    from importlib.metadata import entry_points

    eps = {ep.name: ep for ep in entry_points(group="sketchify.commands")}
    if name not in eps:
        return _fail(f"sketchify {name}", f"the '{name}' command is not installed (reinstall sketchify: "
                                          "pip install -e '.[eval]')")
    return eps[name].load()(list(argv))


def _run(argv) -> int:
    argv = list(argv)
    ap = build_parser()
    if not argv:
        ap.print_help(sys.stderr)
        return 2
    if argv[0] not in SUBCOMMANDS and argv[0] not in ("-h", "--help", "--version"):
        argv = ["sketch"] + argv
    if argv[0] in ("train", "train-painter"):
        return (cmd_train if argv[0] == "train" else cmd_train_painter)(argv[1:])
    if argv[0] == "serve":
        try:
            from .web import main as serve_main
        except ImportError as exc:
            return _fail("sketchify serve", f"needs the web extra ({exc}): pip install 'sketchify[web]'")
        return serve_main(argv[1:])
    if argv[0] in PLUGIN_COMMANDS:
        return _run_plugin(argv[0], argv[1:])
    a = ap.parse_args(argv)
    if a.command is None:
        ap.print_help(sys.stderr)
        return 2
    return a.func(a)


def main(argv=None) -> int:
    """Entry point; Ctrl-C ends quietly with exit status 130 (outputs are written atomically,
    so nothing partial is left)."""
    try:
        return _run(sys.argv[1:] if argv is None else argv)
    except KeyboardInterrupt:
        print("sketchify: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 141


if __name__ == "__main__":
    sys.exit(main())
