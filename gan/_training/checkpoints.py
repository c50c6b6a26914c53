"""Checkpoint files: written atomically (a crash mid-write leaves the old file whole), read
back with their ``format`` checked; and the run's ``config.json``.

Every network's file is a plain dict saved by ``torch.save`` with a ``"format"`` key
(``"sketchify-edges"``, ``"sketchify-lines-train"``, ...): the shipped models are read with
``weights_only=True`` (:func:`read_checkpoint`), a run's own resume file (``last.pt``: optimiser
and random state too) with :func:`load_training_state`.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

__all__ = ["CheckpointError", "read_checkpoint", "save_checkpoint", "load_training_state", "jsonable",
           "write_config", "load_config"]


class CheckpointError(ValueError):
    """A missing, corrupt or foreign checkpoint file."""


def save_checkpoint(path, blob: dict) -> Path:
    """``torch.save(blob)`` to ``path`` atomically (:func:`sketchcore.atomic_write`: a temporary
    file beside it, fsynced, renamed over it); returns the path."""
    import torch

    from sketchcore import atomic_write

    return atomic_write(path, lambda f: torch.save(blob, f))


def read_checkpoint(path, formats, what: str, *, hint: str = "") -> dict:
    """The dict inside a checkpoint file of one of ``formats``, or :class:`CheckpointError`
    naming the file and the reason (missing, unreadable, foreign). ``what`` names the model
    in the messages ("translator", "painter", "outline-network")."""
    import torch

    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"{what} model file not found: {p}{hint}")
    try:
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - any unpickling error means a bad file
        raise CheckpointError(f"{p}: not a readable checkpoint ({type(e).__name__}: {e})") from e
    if not isinstance(blob, dict) or blob.get("format") not in tuple(formats):
        raise CheckpointError(f"{p}: not a sketchify {what} checkpoint")
    return blob


def load_training_state(path, *, map_location="cpu", formats=None, what: str = "training") -> dict:
    """A run's resume file (model, optimiser, step, random state: ``weights_only=False``, so
    only for the run's own files); with ``formats``, a file of another format is a
    :class:`CheckpointError`."""
    import torch

    blob = torch.load(path, map_location=map_location, weights_only=False)
    if formats is not None and (not isinstance(blob, dict) or blob.get("format") not in tuple(formats)):
        raise CheckpointError(f"{path}: not a sketchify {what} checkpoint")
    return blob


def jsonable(extra: dict | None) -> dict:
    """``extra`` as plain JSON data (anything else as its ``str``), to store in a checkpoint."""
    return json.loads(json.dumps(extra or {}, default=str))


def write_config(path, cfg) -> Path:
    """The config dataclass ``cfg`` as indented JSON at ``path``, atomically."""
    from sketchcore import atomic_write_text

    return atomic_write_text(path, json.dumps(dataclasses.asdict(cfg), indent=2) + "\n")


def load_config(cls, path) -> dict:
    """The fields of the dataclass ``cls`` found in a ``config.json`` (others ignored), as a dict."""
    d = json.loads(Path(path).read_text())
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in d.items() if k in names}
