"""How the commands run (private to the command line): the one-line error of a usage error
(:func:`fail`, exit status 2), the list of failed inputs (:func:`report_failures`, exit status
1), the torch check of the commands that need it (:func:`torch_missing`), and the loop that
runs one piece of work per input, a failing input reported while the rest go on
(:func:`run_each`, with :func:`load_noting` turning a reader's warning into a one-line note)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from sketchcore.errors import SketchifyError

if TYPE_CHECKING:
    from .cli_tools import OutputPlan

__all__ = ["fail", "report_failures", "torch_missing", "learned_missing", "BATCH_ERRORS", "frames_note", "load_noting", "run_each"]


def fail(prog: str, exc) -> int:
    print(f"{prog}: error: {exc}", file=sys.stderr)
    return 2


def report_failures(prog: str, failures, n_files: int) -> int:
    """List every failed input on stderr; the exit status of a batch."""
    if not failures:
        return 0
    print(f"{prog}: {len(failures)} of {n_files} input(s) failed:", file=sys.stderr)
    for f, msg in failures:
        print(f"  {f}: {msg}", file=sys.stderr)
    return 1


def torch_missing() -> str | None:
    """None when torch imports, else the one-line reason with the extra to install."""
    try:
        import torch  # noqa: F401
    except ImportError:
        return "needs PyTorch, which is not installed: pip install 'sketchify[torch]'"
    return None


def learned_missing() -> str | None:
    """None when the ``learned`` styles can run (ONNX Runtime with the shipped export, or
    PyTorch; :func:`gan.backend_of`), else the one-line reason, without importing either."""
    import gan

    return gan.runtime_problem()


BATCH_ERRORS = (SketchifyError, ValueError, TypeError, OSError, MemoryError)


def frames_note(files_warned: list) -> None:
    for msg in dict.fromkeys(files_warned):
        print(f"note: {msg}", file=sys.stderr)


def load_noting(load, f, notes, **kw):
    """load_image with its multi-frame warning turned into a one-line note."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        img = load(f, **kw)
    for w in caught:
        if issubclass(w.category, UserWarning):
            notes.append(str(w.message))
    return img


def note_working_size(f, img, max_side, notes) -> None:
    """A note when the default working size (:data:`cli_tools.DEFAULT_MAX_SIDE`) shrank a photo."""
    from .cli_tools import DEFAULT_MAX_SIDE

    if max_side != DEFAULT_MAX_SIDE or max(img.shape[:2]) < DEFAULT_MAX_SIDE:
        return
    try:
        from PIL import Image

        with Image.open(f) as im:
            w, h = im.size
    except (OSError, ValueError):
        return
    if max(w, h) > DEFAULT_MAX_SIDE:
        notes.append(f"{f}: drawn at {img.shape[1]} x {img.shape[0]} px, the default working size "
                     f"(the photo is {w} x {h}; --max-side full draws it at its own size)")


def run_each(prog: str, plan: "OutputPlan", work, *, desc: str, quiet: bool, noun: str = "") -> int:
    """Run ``work(file, target, notes) -> message`` for every input: a failing file is
    reported and the batch goes on; the exit status is 1 if any failed. ``noun`` (e.g.
    "sketch(es)") adds a closing "wrote N ... to FOLDER/" line for folder outputs."""
    import warnings

    failures: list[tuple[Path, str]] = []
    notes: list[str] = []
    pairs = list(zip(plan.files, plan.targets))
    each = pairs
    if not quiet and len(pairs) >= 2:  # a progress bar (tqdm imported only for one)
        from tqdm import tqdm

        each = tqdm(pairs, desc=desc, unit="img", file=sys.stderr)
    for f, target in each:
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", UserWarning)
                msg = work(f, target, notes)
        except BATCH_ERRORS as exc:
            failures.append((f, str(exc) or type(exc).__name__))
            continue
        finally:  # a library's warning becomes one "note:" line, not a source path and line number
            notes.extend(str(w.message) for w in caught if issubclass(w.category, UserWarning))
        if msg and not quiet:
            print(msg)
    frames_note(notes)
    if noun and not plan.single and not quiet:
        print(f"wrote {len(pairs) - len(failures)} {noun} to {plan.out}/")
    return report_failures(prog, failures, len(pairs))
