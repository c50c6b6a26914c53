"""The outline network (Stage B v2) and its heads, with their trainers.

One encoder, :class:`PiDiNet` (pixel difference convolutions, multi-scale side outputs), and
up to three heads read in one pass: the boundary map (object outlines, BSDS500), the artists'
lines (``line_head``) and the pencil tone (``tone_head``). The shipped checkpoint is
``gan/weights/edges.pt`` (:data:`DEFAULT_EDGES`; see ``gan/weights/MODEL_CARD_edges.md``).

Modules, by what a reader looks for:

* the network: :mod:`.pdc` (pixel difference convolutions), :mod:`.network` (:class:`PiDiNet`,
  :class:`ToneDecoder`), :mod:`.grow` (:func:`grow_pidinet`), :mod:`.checkpoint`
  (:func:`save_edges`, :func:`load_edges`);
* on photos: :mod:`.predict` (:func:`predict_heads`, :func:`predict_edges`,
  :func:`predict_sketch`, :class:`EdgeDetector`);
* training data and losses: :mod:`.bsds` (BSDS500 with every annotator, pyEdgeEval scores),
  :mod:`.augment` (scales, rotations, crops), :mod:`.line_data` (the artists' line target,
  faces pasted into scenes, held-apart scores), :mod:`.losses`;
* the trainers, one per head, each with its config dataclass and ``main`` (the commands are
  ``gan/train_*.py``): :mod:`.edge_trainer` (``python -m gan.train_edges``), :mod:`.tone_trainer`
  (``python -m gan.train_tone``), :mod:`.line_trainer` (``python -m gan.train_lines``) and
  :mod:`.e2e_trainer` (``python -m gan.train_lines_e2e``: the line head through the soft SDF
  rasterizer).
"""

from __future__ import annotations

from .augment import EdgeAugmenter, mixed_batch
from .bsds import load_bsds_train, load_synth_edges, score_maps, val_names, write_val_maps
from .checkpoint import DEFAULT_EDGES, load_edges, save_edges
from .e2e_trainer import E2ETrainConfig, export_lines_e2e, score_vector_held_apart, train_lines_e2e
from .edge_trainer import EdgeTrainConfig, train_edges
from .grow import grow_pidinet
from .line_data import LineAugmenter, cufs_faces, held_apart_scores, line_target, score_held_apart
from .line_trainer import LineTrainConfig, export_lines, train_lines
from .losses import consensus_bce, dice_loss, edge_loss, line_loss, soft_bce, soft_dice
from .network import PiDiNet, ToneDecoder, count_parameters
from .pdc import PDC_TYPES, PDCConv, pdc_explicit, pdc_kernel
from .predict import EdgeDetector, cached_edge_detector, predict_edges, predict_heads, predict_sketch
from .tone_trainer import ToneTrainConfig, train_tone

__all__ = ["EdgeAugmenter", "mixed_batch", "load_bsds_train", "load_synth_edges", "score_maps", "val_names",
           "write_val_maps", "DEFAULT_EDGES", "load_edges", "save_edges", "E2ETrainConfig", "export_lines_e2e",
           "score_vector_held_apart", "train_lines_e2e", "EdgeTrainConfig", "train_edges", "grow_pidinet",
           "LineAugmenter", "cufs_faces", "held_apart_scores", "line_target", "score_held_apart", "LineTrainConfig",
           "export_lines", "train_lines", "consensus_bce", "dice_loss", "edge_loss", "line_loss", "soft_bce",
           "soft_dice", "PiDiNet", "ToneDecoder", "count_parameters", "PDC_TYPES", "PDCConv", "pdc_explicit",
           "pdc_kernel", "EdgeDetector", "cached_edge_detector", "predict_edges", "predict_heads", "predict_sketch",
           "ToneTrainConfig", "train_tone"]
