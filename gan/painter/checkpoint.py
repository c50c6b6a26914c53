"""Checkpoint files of the painter network (:func:`save_painter` / :func:`load_painter`) and
the network shipped with the package (:data:`DEFAULT_PAINTER`)."""

from __future__ import annotations

from pathlib import Path

from .._training.checkpoints import CheckpointError, jsonable, read_checkpoint, save_checkpoint
from .network import PainterNet

__all__ = ["save_painter", "load_painter", "cached_painter", "DEFAULT_PAINTER"]

#: the painter network shipped with the package (see gan/weights/MODEL_CARD_painter.md)
DEFAULT_PAINTER = Path(__file__).resolve().parents[1] / "weights" / "painter.pt"


def save_painter(path, net: PainterNet, extra: dict | None = None) -> Path:
    """Write a painter checkpoint (architecture, weights, ``extra`` as JSON) atomically."""
    blob = {"format": "sketchify-painter", "version": 1,
            "arch": {"strokes": net.strokes, "decoder": net.decoder, "width": net.width, "size": net.size,
                     "hidden": net.hidden, "per_cell": net.per_cell, "reach": net.reach},
            "model": net.state_dict(), "extra": jsonable(extra)}
    return save_checkpoint(path, blob)


def load_painter(path) -> tuple[PainterNet, dict]:
    """(painter network in eval mode, metadata) of a ``sketchify train-painter`` checkpoint;
    :class:`gan.CheckpointError` names the file and the reason."""
    blob = read_checkpoint(path, ("sketchify-painter",), "painter")
    try:
        net = PainterNet(**blob["arch"])
        net.load_state_dict(blob["model"])
    except (KeyError, RuntimeError, TypeError, ValueError) as e:
        raise CheckpointError(f"{path}: checkpoint does not match the painter network ({e})") from e
    return net.eval(), blob.get("extra", {})


_PAINTER_CACHE: dict = {}


def cached_painter(path) -> tuple[PainterNet, dict]:
    """:func:`load_painter` once per checkpoint path per process (the CLI checks the file
    before any work, then paints every photo with the same network)."""
    key = str(Path(path).resolve())
    if key not in _PAINTER_CACHE:
        _PAINTER_CACHE[key] = load_painter(path)
    return _PAINTER_CACHE[key]
