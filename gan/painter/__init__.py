"""The feed-forward painter (Im2Painting): photo -> a few hundred brush strokes in one pass.

* :mod:`.network` — :class:`PainterNet` (ResNet-18-style encoder; ``fc``, ``lstm`` or ``grid``
  decoder) and :func:`grow_painter` (Net2Net widening);
* :mod:`.checkpoint` — :func:`save_painter`, :func:`load_painter`, :func:`cached_painter` and
  the shipped ``gan/weights/painter.pt`` (:data:`DEFAULT_PAINTER`; see
  ``gan/weights/MODEL_CARD_painter.md``);
* :mod:`.trainer` — :class:`PainterConfig` and :func:`train_painter` (no stroke supervision:
  the strokes are rendered by ``painting`` and compared with the photo), run by
  ``sketchify train-painter``.
"""

from __future__ import annotations

from .checkpoint import DEFAULT_PAINTER, cached_painter, load_painter, save_painter
from .network import DECODERS, PainterNet, grow_painter
from .trainer import PainterConfig, default_loss, train_painter, with_solved_colours

__all__ = ["DEFAULT_PAINTER", "cached_painter", "load_painter", "save_painter", "DECODERS", "PainterNet",
           "grow_painter", "PainterConfig", "default_loss", "train_painter", "with_solved_colours"]
