"""The old path of :mod:`gan.painter`, kept for callers outside ``gan`` that still import it
(``tests/painting/test_brushes.py``, ``tests/sketchify/test_paint_cli.py``: ``_photo_batches``,
``_start``, ``_train_step``). New code imports from ``gan`` or ``gan.painter``."""

from __future__ import annotations

from .painter.checkpoint import DEFAULT_PAINTER, cached_painter, load_painter, save_painter
from .painter.network import DECODERS, PainterNet, grow_painter
from .painter.trainer import (PainterConfig, _photo_batches, _start, _train_step, default_loss,
                              train_painter, with_solved_colours)

__all__ = ["DEFAULT_PAINTER", "cached_painter", "load_painter", "save_painter", "DECODERS", "PainterNet", "grow_painter",
           "PainterConfig", "_photo_batches", "_start", "_train_step", "default_loss", "train_painter",
           "with_solved_colours"]
