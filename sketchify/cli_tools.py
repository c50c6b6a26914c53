"""The command line's public helpers: what other packages' commands need to behave like
``sketchify``'s (``sketchify compare`` of the ``evaluation`` package uses them).

* :class:`UsageError` — a bad option or path, found before any work; a command prints it as
  ``PROG: error: MESSAGE`` and exits with status 2.
* :func:`check_number` — the range check of one numeric option; its message names the flag
  (``--min-length must be a finite number >= 0 and <= 10000, got -1.0``). The range itself
  is decided by :func:`sketchcore.checks.check_range`, the one range check of the project.
* :func:`expand_inputs` — files and folders (their images, sorted) -> files.
* :class:`OutputPlan` — where each input's outputs go (``-o`` one file or a folder), checked
  before any work.
* :func:`check_paths` — empty and NUL-holding path options refused before any work.
* :data:`MAX_SIDE_LIMIT` — the largest ``--max-side`` / ``--width``; :data:`SKETCH_SUFFIXES`,
  :data:`TRACE_SUFFIXES`, :data:`PAINT_SUFFIXES` — the endings that make ``-o`` one file.

Example (a command of another package)::

    from sketchify.cli_tools import MAX_SIDE_LIMIT, UsageError, check_number, expand_inputs

    try:
        check_number("--max-side", a.max_side, lo=1, hi=MAX_SIDE_LIMIT, integer=True)
        photos = expand_inputs(a.photos)
    except UsageError as exc:
        print(f"mytool: error: {exc}", file=sys.stderr)
        return 2
"""

from __future__ import annotations

import argparse

import math
import os
from pathlib import Path

from sketchcore.checks import check_range
from sketchcore.errors import SketchifyError
from sketchcore.io import IMAGE_EXTENSIONS

__all__ = ["UsageError", "check_number", "expand_inputs", "OutputPlan", "check_paths", "MAX_SIDE_LIMIT",
           "DEFAULT_MAX_SIDE", "max_side_arg", "SKETCH_SUFFIXES", "TRACE_SUFFIXES", "PAINT_SUFFIXES"]

#: file-name endings that make ``-o`` a single output file (anything else is a folder)
SKETCH_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".webp", ".bmp", ".svg")
TRACE_SUFFIXES = (".svg",)
PAINT_SUFFIXES = (".png", ".jpg", ".jpeg", ".svg")
#: the largest --max-side / --width accepted (longer side, px)
MAX_SIDE_LIMIT = 16384
#: the working size (longer side, px) that ``sketchify PHOTO`` and ``sketchify batch`` shrink
#: larger photos to unless ``--max-side`` says otherwise (``--max-side full``: the photo's own
#: size): a 12 MP phone photo then takes about 4 s in process in the default style (``learned``)
#: on 2 cores instead of about 50 s, and under 1 GB (``benchmarks/profile_stages.py --max-side``,
#: docs/results.md "Speed at the sizes people take")
DEFAULT_MAX_SIDE = 1600


def max_side_arg(text: str):
    """argparse type of ``--max-side``: an integer, or ``full`` (None: no downscaling)."""
    t = str(text).strip().lower()
    if t in ("full", "none"):
        return None
    try:
        return int(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer number of pixels or 'full', got {text!r}") from None


class UsageError(SketchifyError):
    """A bad option or path, found before any work (exit status 2)."""


def check_number(flag: str, value, *, lo=None, hi=None, lo_open=False, integer=False, allow_none=True):
    """Range check of one option, before any work: returns ``value`` unchanged, or raises
    :class:`UsageError` naming ``flag``.

    ``lo`` / ``hi``: the bounds (None: unbounded on that side), ``lo`` excluded with
    ``lo_open``; ``integer``: the value must be a whole number; ``allow_none``: None (an
    option left out) passes, else it is "``flag`` is required". The range is decided by
    :func:`sketchcore.checks.check_range`; the message is the command line's, in words a
    user types (``--tolerance must be a finite number > 0 and <= 100, got 0.0``)."""
    if value is None:
        if allow_none:
            return None
        raise UsageError(f"{flag} is required")
    try:
        whole = not integer or int(value) == value
    except (OverflowError, ValueError):  # NaN and infinity are not whole numbers
        whole = False
    try:
        v = float(value)
    except OverflowError:  # an integer of 309+ digits: out of every range
        v = math.inf
    if isinstance(value, bool) or not whole:
        raise UsageError(f"{flag} must be an integer, got {value!r}")
    try:
        check_range(v, flag, -math.inf if lo is None else lo, math.inf if hi is None else hi, lo_open=lo_open)
    except ValueError:
        raise UsageError(f"{flag} must be a finite number {_range_words(lo, hi, lo_open)}, got {value!r}") from None
    return value


def _range_words(lo, hi, lo_open: bool) -> str:
    """``>= 0 and <= 100``, ``> 0``, ``<= 5``: a range as the command line says it."""
    lo_s = "" if lo is None else (f"> {lo}" if lo_open else f">= {lo}")
    hi_s = "" if hi is None else f"<= {hi}"
    return " and ".join(x for x in (lo_s, hi_s) if x)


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
