"""Evaluation: the judge on top of the stages (it may import ``sketchify``; nothing imports it).

One method registry (:data:`METHODS`, records of :class:`Method`) feeds every runner: the
comparison report (:func:`evaluation.compare.compare`, ``sketchify compare``), the BSDS500 boundary benchmark
(:data:`EDGE_METHODS`, :func:`run_bsds`), similarity to artist sketches
(:data:`SKETCH_METHODS`, ``python -m evaluation cufs``, scored with SSIM, edge F and the
face-sketch measure :func:`scoot`) and the tracer benchmark (:data:`TRACERS`); plus a timing
harness.
"""

from sketchcore.lazy import lazy_exports


from ._bench import format_ratios, time_methods
from ._methods import (DEFAULT_METHODS, EDGE_METHODS, METHODS, SKETCH_METHODS, TRACERS, Method, Output,
                       edge_method, method_status)
from ._tracers import available as tracers_available
from ._tracers import count_paths_segments, fidelity, render_svg, tracer_status
from .scoot import scoot

__all__ = ["METHODS", "DEFAULT_METHODS", "Method", "Output", "method_status", "EDGE_METHODS", "edge_method",
           "SKETCH_METHODS", "TRACERS", "tracer_status", "tracers_available", "count_paths_segments",
           "render_svg", "fidelity", "time_methods", "format_ratios", "scoot",
           "run_bsds", "score_bsds", "write_edge_maps", "list_bsds_images"]

_LAZY = {"run_bsds": "bsds", "score_bsds": "bsds", "write_edge_maps": "bsds", "list_bsds_images": "bsds"}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)
