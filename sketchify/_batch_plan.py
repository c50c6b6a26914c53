"""What a batch is to do and what it did (private to :func:`sketchify.batch`; see
:mod:`sketchify._batch` for the whole story).

* **Names** — :func:`plan_outputs`: (input file, output path relative to OUT) for every input,
  a function of the input alone; two inputs that would write one file are a
  :class:`BatchUsageError` before any work.
* **Parameters** — :func:`_params`: everything that decides an output's bytes (the style and
  its resolved parameters, the model files' hashes, the vector and paint options), and its
  hash (:func:`_params_hash`), by which a rerun knows an output is still valid.
* **Manifest** — :class:`Manifest` (``OUT/.sketchify-batch/manifest.sqlite``, written by the
  driver alone): per output, the input's SHA-256, the parameters, the output files' SHA-256
  and the status; :func:`_verdict` says whether a recorded output is kept or why it is redone.
  :func:`_attempts` counts the task starts of ``attempts.jsonl``; :func:`_remove_temporaries`
  clears what a killed worker left.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
import time
from pathlib import Path

from sketchcore.errors import SketchifyError
from sketchcore.io import IMAGE_EXTENSIONS

__all__ = ["BATCH_DIR", "BatchUsageError", "plan_outputs", "Manifest"]

BATCH_DIR = ".sketchify-batch"
_SCHEMA = """CREATE TABLE IF NOT EXISTS outputs (
    key TEXT PRIMARY KEY, input TEXT NOT NULL, input_sha256 TEXT, params_sha256 TEXT NOT NULL,
    params TEXT NOT NULL, files TEXT NOT NULL, status TEXT NOT NULL, error TEXT,
    attempts INTEGER NOT NULL DEFAULT 0, seconds REAL, updated TEXT NOT NULL)"""


class BatchUsageError(SketchifyError, ValueError):
    """A batch that cannot start (names that collide, no inputs, a bad option)."""


# ------------------------------------------------------------------------------------ planning


def _images_under(folder: Path, skip: Path | None = None) -> list[Path]:
    """Image files under ``folder`` (recursively), without those under ``skip`` (the output
    folder, when it lies inside an input folder) or in a manifest folder."""
    skip_r = os.path.realpath(skip) if skip is not None else None
    out = []
    for p in folder.rglob("*"):
        if p.suffix.lower() not in IMAGE_EXTENSIONS or BATCH_DIR in p.parts or not p.is_file():
            continue
        if skip_r is not None and os.path.realpath(p).startswith(skip_r + os.sep):
            continue
        out.append(p)
    return sorted(out)


def _check_not_nested(folder: Path, out: Path) -> None:
    """An input folder that is the output folder, or lies inside it, is refused: the outputs
    would be written among the inputs and read as inputs on the next run (an output folder
    inside an input folder is fine: its files are left out of the inputs)."""
    f, o = os.path.normcase(os.path.realpath(folder)), os.path.normcase(os.path.realpath(out))
    if f == o:
        raise BatchUsageError(f"the output folder {str(out)!r} is the input folder {str(folder)!r}: the outputs "
                              "would land among the photos and be read as inputs on a rerun; give another "
                              "output folder (one inside it, e.g. -o " + os.path.join(str(folder), "sketches")
                              + ", is fine)")
    if f.startswith(o.rstrip(os.sep) + os.sep):
        raise BatchUsageError(f"the input folder {str(folder)!r} lies inside the output folder {str(out)!r}: "
                              "its photos would be taken for outputs; give an output folder outside it")


def plan_outputs(inputs, out, *, kind: str = "sketch", fmt: str = "png") -> list[tuple[Path, str]]:
    """(input file, output path relative to ``out``) for every input image, in order.

    Files give ``<stem>_<ext>.<fmt>`` at the top of ``out``; a folder's images (recursively)
    keep their sub-folders, under the folder's own name when there are several inputs. Raises
    :class:`BatchUsageError` when two inputs would write the same name (case-insensitively) or
    an output would be one of the inputs."""
    inputs = [Path(p) for p in ([inputs] if isinstance(inputs, (str, os.PathLike)) else inputs)]
    if not inputs:
        raise BatchUsageError("no inputs")
    suffix = {"svg": ".svg", "paint": "_paint.png"}.get(kind, f".{fmt}")
    several = len(inputs) > 1
    pairs: list[tuple[Path, str]] = []
    for p in inputs:
        if p.is_dir():
            _check_not_nested(p, Path(out))
            found = _images_under(p, skip=Path(out))
            if not found:
                raise BatchUsageError(f"no images in folder {str(p)!r} (looked for {', '.join(IMAGE_EXTENSIONS)})")
            base = Path(p.resolve().name) if several else Path()
            for f in found:
                rel = f.relative_to(p).parent
                pairs.append((f, str(base / rel / _name(f, suffix))))
        else:
            pairs.append((p, _name(p, suffix)))
    seen: dict[str, Path] = {}
    for f, rel in pairs:
        k = rel.lower()
        if k in seen:
            raise BatchUsageError(f"inputs {str(seen[k])!r} and {str(f)!r} would both write {rel!r} in "
                                  f"{str(out)!r}; rename one or use two runs")
        seen[k] = f
    ins = {os.path.normcase(os.path.realpath(f)) for f, _ in pairs}
    for _, rel in pairs:
        if os.path.normcase(os.path.realpath(Path(out) / rel)) in ins:
            raise BatchUsageError(f"output {str(Path(out) / rel)!r} is one of the inputs; refusing to overwrite it")
    return pairs


def _name(f: Path, suffix: str) -> str:
    ext = f.suffix.lstrip(".")
    return f"{f.stem}_{ext}{suffix}" if ext else f"{f.stem}{suffix}"


def _sha256_file(p: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


# ------------------------------------------------------------------------------------ parameters


def _vector_options(options, paper, vector, svg) -> tuple[dict, dict]:
    """(vectorize keywords, save_svg keywords) of the records (or the older dicts)."""
    from ._options import PaperOptions, TraceOptions

    if (options is not None or paper is not None) and (vector or svg):
        raise ValueError("give options= / paper= or the older vector= / svg= dicts, not both")
    if options is None and paper is None:
        return dict(vector or {}), dict(svg or {})
    options = TraceOptions() if options is None else options
    paper = PaperOptions() if paper is None else paper
    if not isinstance(options, TraceOptions) or not isinstance(paper, PaperOptions):
        raise TypeError("options must be a sketchify.TraceOptions and paper a sketchify.PaperOptions")
    return {**options.kwargs(), **paper.hatch_kwargs()}, paper.svg_kwargs()


def _params(kind, style, fmt, overrides, max_side, max_pixels, vector, svg, paint) -> dict:
    """Everything that decides an output's bytes, with the model files' hashes."""
    from . import __version__
    from ._styles import get_style

    p = {"kind": kind, "fmt": fmt, "max_side": max_side, "max_pixels": max_pixels, "version": __version__}
    if kind in ("sketch", "svg"):
        resolved = get_style(style).check(overrides)
        p["style"] = style
        p["overrides"] = dict(sorted(overrides.items()))
        p["style_params"] = {k: (str(v) if isinstance(v, Path) else v) for k, v in sorted(resolved.items())}
        files = {}
        for k, v in resolved.items():
            if v is None and k in _DEFAULT_MODELS:  # the shipped weights: their bytes decide the output
                v = _default_model(k)
            if isinstance(v, (str, Path)) and len(str(v)) < 4096 and Path(v).is_file():
                files[k] = _sha256_file(Path(v))
        if files:
            p["model_sha256"] = files
    if kind == "svg":
        p["vector"], p["svg"] = dict(vector), dict(svg)
    if kind == "paint":
        p["paint"] = dict(paint)
    return json.loads(json.dumps(p, sort_keys=True, default=str))


#: style parameters that name a model file, None meaning the shipped one
_DEFAULT_MODELS = ("model", "edges")


def _default_model(key: str):
    try:
        import gan

        return gan.DEFAULT_MODEL if key == "model" else gan.DEFAULT_EDGES
    except Exception:  # no torch: the style cannot run anyway
        return None


def _params_hash(params: dict) -> str:
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()


# ------------------------------------------------------------------------------------ manifest


class Manifest:
    """The batch's record (SQLite, written by the driver alone)."""

    def __init__(self, out: Path):
        (out / BATCH_DIR).mkdir(parents=True, exist_ok=True)
        self.path = out / BATCH_DIR / "manifest.sqlite"
        try:
            self.db = sqlite3.connect(self.path, timeout=30)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            self.db.execute(_SCHEMA)
            self.db.commit()
        except sqlite3.DatabaseError as exc:
            raise BatchUsageError(f"the manifest {str(self.path)!r} cannot be read ({exc}); move it away to "
                                  "start the batch afresh") from None

    def get(self, key: str):
        cur = self.db.execute("SELECT input_sha256, params_sha256, files, status, attempts FROM outputs WHERE key=?",
                              (key,))
        return cur.fetchone()

    def put(self, key, *, input, input_sha256, params, params_sha256, files, status, error=None, attempts=0,
            seconds=None):
        self.db.execute("INSERT OR REPLACE INTO outputs VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                        (key, str(input), input_sha256, params_sha256, json.dumps(params), json.dumps(files),
                         status, error, int(attempts), seconds, time.strftime("%Y-%m-%dT%H:%M:%S")))
        self.db.commit()

    def close(self):
        self.db.close()


def _verdict(row, input_sha, params_sha, out: Path) -> str | None:
    """None when the recorded output can be kept, else why it is redone."""
    if row is None:
        return "new"
    in_sha, p_sha, files, status, _ = row
    if status != "done":
        return "failed before"
    if p_sha != params_sha:
        return "other parameters"
    if in_sha != input_sha:
        return "input changed"
    for rel, sha in json.loads(files).items():
        got = _sha256_file(out / rel)
        if got is None:
            return "output missing"
        if got != sha:
            return "output corrupt"
    return None


def _attempts(out: Path) -> dict:
    counts: dict = {}
    try:
        with open(out / BATCH_DIR / "attempts.jsonl", encoding="utf-8") as f:
            for line in f:
                try:
                    k = json.loads(line)["key"]
                except (ValueError, KeyError):
                    continue
                counts[k] = counts.get(k, 0) + 1
    except OSError:
        pass
    return counts


def _remove_temporaries(out: Path) -> int:
    n = 0
    for p in out.rglob(".sk-*.part"):
        try:
            p.unlink()
            n += 1
        except OSError:
            pass
    return n
