"""Stage B: the learned networks of Sketchify, their data and their training.

The package is laid out in rooms; every public name below is importable from ``gan`` itself
(``from gan import PiDiNet``), and torch is imported on the first use of a name, so
``import gan`` is cheap.

* ``gan/edges/`` — the outline network (Stage B v2), what the ``learned`` styles draw with:
  :class:`PiDiNet` (pixel difference convolutions) with its boundary map and two decoder
  heads on the shared encoder, the artists' lines and the pencil tone (:class:`ToneDecoder`);
  :func:`predict_heads` / :class:`EdgeDetector` on photos; checkpoints (:func:`load_edges`,
  ``weights/edges.pt``); its four trainers: the outline (``python -m gan.train_edges``), the
  tone head (``python -m gan.train_tone``), the line head (``python -m gan.train_lines``) and
  the line head end to end through the rasterizer (``python -m gan.train_lines_e2e``);
  ``python -m gan.eval_edges`` scores a checkpoint on BSDS500.
* ``gan/translator/`` — the v1 translator: a two-head U-Net (:class:`UNetTranslator`) on the
  photo and the Stage A maps, trained against PatchGAN discriminators; :class:`Translator`,
  ``weights/learned.pt``; ``sketchify train`` / ``python -m gan.train`` (resume, DDP).
* ``gan/painter/`` — the feed-forward painter (:class:`PainterNet`: photo -> brush strokes),
  ``weights/painter.pt``, ``sketchify train-painter`` (:func:`train_painter`).
* ``gan/datasets.py`` — the training pairs every room reads (BSDS500, CUFS, synthetic
  renders, photo folders: :class:`Pair`), and ``gan/synth.py`` — the pyvista renders
  (``python -m gan.synth``).
* ``gan/_training/`` — the toolkit the trainers share: config dataclass -> command line
  (:func:`dataclass_from_args`), field checks, atomic checkpoints (:class:`CheckpointError`),
  ``log.jsonl``, the warm-up + cosine learning rate.
* ``gan/weights/`` — the shipped checkpoints and their model cards.

``gan/train*.py`` and ``gan/eval_edges.py`` are the ``python -m`` entry points (each a few
lines calling its room); ``gan/_grow.py`` is the Net2Net widening both ``grow_pidinet`` and
``grow_painter`` use.
"""

from __future__ import annotations

from sketchcore.lazy import lazy_exports


#: every public name -> the room (subpackage or module of gan) that defines it
_NAMES = {
    # the v1 translator
    "UNetTranslator": "translator", "PatchDiscriminator": "translator", "init_weights": "translator",
    "GANLoss": "translator", "tv_loss": "translator", "balanced_bce": "translator", "VGG16Features": "translator",
    "load_vgg16": "translator", "PerceptualLoss": "translator", "feature_matching_loss": "translator",
    "CropDataset": "translator",
    "stage_a_maps": "translator", "make_input": "translator", "input_channels": "translator",
    "STAGE_A_MAPS": "translator",
    "save_translator": "translator", "load_translator": "translator", "Translator": "translator",
    "cached_translator": "translator", "DEFAULT_MODEL": "translator",
    "TrainConfig": "translator", "train": "translator", "build_datasets": "translator",
    "evaluate_translator": "translator", "config_from_args": "translator",
    # the training pairs
    "Pair": "datasets", "bsds_pairs": "datasets", "cufs_pairs": "datasets", "cufs_split": "datasets",
    "cufs_holdout": "datasets", "synthetic_pairs": "datasets", "pencil_pairs": "datasets", "folder_pairs": "datasets",
    # the painter
    "PainterNet": "painter", "PainterConfig": "painter", "train_painter": "painter", "default_loss": "painter",
    "save_painter": "painter", "load_painter": "painter", "cached_painter": "painter", "grow_painter": "painter",
    "DEFAULT_PAINTER": "painter",
    # the outline network, its heads and trainers
    "PiDiNet": "edges", "PDCConv": "edges", "pdc_kernel": "edges", "save_edges": "edges", "load_edges": "edges",
    "predict_edges": "edges", "predict_heads": "edges", "predict_sketch": "edges", "EdgeDetector": "edges",
    "cached_edge_detector": "edges", "DEFAULT_EDGES": "edges", "OnnxEdgeDetector": "edges",
    "cached_runtime": "edges", "onnx_problem": "edges", "onnx_manifest": "edges", "export_onnx": "edges",
    "BACKENDS": "edges", "backend_of": "edges", "runtime_problem": "edges", "set_threads": "edges", "ToneDecoder": "edges", "grow_pidinet": "edges",
    "EdgeTrainConfig": "edges", "train_edges": "edges", "consensus_bce": "edges", "dice_loss": "edges",
    "ToneTrainConfig": "edges", "train_tone": "edges",
    "LineTrainConfig": "edges", "train_lines": "edges", "line_target": "edges", "export_lines": "edges",
    "E2ETrainConfig": "edges", "train_lines_e2e": "edges", "export_lines_e2e": "edges",
    # the training toolkit
    "CheckpointError": "_training", "read_checkpoint": "_training", "dataclass_from_args": "_training",
    "add_dataclass_flags": "_training",
}

__all__ = sorted(_NAMES)


__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
