"""Stage C of Sketchify: line drawings into open quadratic-Bézier strokes and clean SVG.

Tracing, fitting and SVG need only NumPy/SciPy/scikit-image/nlopt; the rasterizer and the
refinement need torch (imported lazily). :mod:`vectorize.bezier` holds the curve geometry
(evaluation, derivative, closest point, length, curvature) that fitting, refinement, the
rasterizer and ``painting`` share. SVG: :mod:`vectorize._svg_write` writes it (:func:`to_svg`),
:mod:`vectorize._svg_read` reads it strictly (:func:`read_svg`; its value grammars and curve
geometry in :mod:`vectorize._svg_geometry`), :mod:`vectorize._order` orders chains for the pen.
"""

from sketchcore.lazy import lazy_exports


from . import bezier
from ._api import DETAIL_LEVELS, DetailLevel, detail_params, vectorize_ink
from ._fit import FitParams, fit_path, fit_paths
from ._hatch import HATCH_ANGLES, hatch, line_thresholds, pen_px, pen_spacing
from ._stipple import pen_up_travel, stipple, stipple_points, stipple_tone_error, tsp_order
from ._streamlines import streamline_hatch
from ._refine import RefineParams, refine
from ._strokes import StrokeSet
from ._order import chain_ends, order_chains, pen_travel
from ._svg_read import SVGReadError, read_svg
from ._svg_write import (DEFAULT_PEN_WIDTH_MM, DETAIL_FRACTION, INK_MODES, LAYER_COLORS, LAYER_NAMES, PAPER_SIZES_MM, WIDTH_MODES,
                         assign_layers, parse_layers, to_svg, write_svg)
from ._vpype import to_line_collection, to_vpype_document
from ._trace import TracedPath, binarize, trace_paths

__all__ = ["StrokeSet", "to_line_collection", "to_vpype_document", "hatch", "streamline_hatch", "stipple",
           "stipple_points", "stipple_tone_error", "tsp_order", "pen_up_travel", "HATCH_ANGLES", "line_thresholds", "pen_px", "pen_spacing", "trace_paths", "binarize", "TracedPath", "fit_path", "fit_paths",
           "FitParams", "refine", "RefineParams", "to_svg", "write_svg", "read_svg", "SVGReadError",
           "order_chains", "pen_travel", "PAPER_SIZES_MM", "LAYER_NAMES", "LAYER_COLORS", "INK_MODES",
           "DEFAULT_PEN_WIDTH_MM", "WIDTH_MODES", "assign_layers", "parse_layers", "DETAIL_FRACTION", "chain_ends", "vectorize_ink", "DETAIL_LEVELS", "DetailLevel",
           "detail_params", "bezier", "rasterize", "rasterize_dense", "Rasterizer", "closest_t", "bezier_points",
           "coverage", "near_pairs", "background_canvas", "check_strokes"]

_RASTER = {"rasterize", "rasterize_dense", "Rasterizer", "closest_t", "bezier_points", "coverage", "near_pairs",
           "background_canvas", "check_strokes"}

__getattr__, __dir__ = lazy_exports(__name__, {name: "_raster" for name in _RASTER})  # torch on first use
