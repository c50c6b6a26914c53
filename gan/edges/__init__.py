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
  :func:`predict_sketch`, :class:`EdgeDetector`: PyTorch), :mod:`.runtime`
  (:class:`OnnxEdgeDetector`: ONNX Runtime, no torch; :func:`cached_runtime` picks one),
  :mod:`.heads` (the scales and tiles both share), :mod:`.export` (:func:`export_onnx`);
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

from sketchcore.lazy import lazy_exports

#: every public name -> the module that defines it; torch is imported on the first use of a
#: name that needs it (the ONNX Runtime path, :mod:`.runtime` and :mod:`.heads`, never does)
_NAMES = {
    "EdgeAugmenter": "augment", "mixed_batch": "augment",
    "load_bsds_train": "bsds", "load_synth_edges": "bsds", "score_maps": "bsds", "val_names": "bsds",
    "write_val_maps": "bsds",
    "DEFAULT_EDGES": "runtime", "OnnxEdgeDetector": "runtime", "cached_runtime": "runtime",
    "onnx_problem": "runtime", "onnx_manifest": "runtime", "BACKENDS": "runtime", "backend_of": "runtime", "runtime_problem": "runtime", "set_threads": "runtime",
    "load_edges": "checkpoint", "save_edges": "checkpoint",
    "E2ETrainConfig": "e2e_trainer", "export_lines_e2e": "e2e_trainer",
    "score_vector_held_apart": "e2e_trainer", "train_lines_e2e": "e2e_trainer",
    "EdgeTrainConfig": "edge_trainer", "train_edges": "edge_trainer",
    "grow_pidinet": "grow",
    "LineAugmenter": "line_data", "cufs_faces": "line_data", "held_apart_scores": "line_data",
    "line_target": "line_data", "score_held_apart": "line_data",
    "LineTrainConfig": "line_trainer", "export_lines": "line_trainer", "train_lines": "line_trainer",
    "consensus_bce": "losses", "dice_loss": "losses", "edge_loss": "losses", "line_loss": "losses",
    "soft_bce": "losses", "soft_dice": "losses",
    "PiDiNet": "network", "ToneDecoder": "network", "count_parameters": "network",
    "PDC_TYPES": "pdc", "PDCConv": "pdc", "pdc_explicit": "pdc", "pdc_kernel": "pdc",
    "EdgeDetector": "predict", "cached_edge_detector": "predict", "predict_edges": "predict",
    "predict_heads": "predict", "predict_sketch": "predict",
    "ToneTrainConfig": "tone_trainer", "train_tone": "tone_trainer",
    "export_onnx": "export",
}

__all__ = sorted(_NAMES)


__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
