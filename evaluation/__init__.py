"""Evaluation: the BSDS500 boundary benchmark and a timing harness."""

from ._bench import format_ratios, time_methods
from ._methods import EDGE_METHODS, edge_method

__all__ = ["EDGE_METHODS", "edge_method", "time_methods", "format_ratios",
           "run_bsds", "score_bsds", "write_edge_maps"]


def __getattr__(name):
    if name in ("run_bsds", "score_bsds", "write_edge_maps", "list_bsds_images"):
        from . import bsds

        return getattr(bsds, name)
    raise AttributeError(f"module 'evaluation' has no attribute {name!r}")
