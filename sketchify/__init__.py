"""Sketchify: photographs into pencil and ink sketches.

Public API::

    import sketchify
    ink, rendered, *_ = sketchify.sketch("photo.jpg", style="pencil")
    sketchify.save_image("out.png", rendered)
"""

from ._api import Sketch, sketch
from sketchcore.errors import (ImageReadError, ImageTooLargeError, ImageWriteError, MemoryLimitError, MultiFrameWarning,
                               SketchifyError)
from sketchcore.memory import MEMORY_MODEL, available_memory
from sketchcore.io import DEFAULT_MAX_PIXELS, load_image, save_image
from ._paint import Painting, paint, save_painting
from ._styles import DEFAULT_REFINE_STEPS, STYLES, Style, default_style, get_style, parse_overrides
from ._batch import BatchReport, batch
from ._options import PaperOptions, TraceOptions
from ._vector import hatch_tone, prepare_image, save_svg, style_parts, trace, vectorize

__all__ = ["sketch", "Sketch", "batch", "BatchReport", "vectorize", "TraceOptions", "PaperOptions", "trace", "save_svg", "paint", "Painting", "save_painting", "STYLES", "DEFAULT_REFINE_STEPS", "default_style", "Style", "get_style", "load_image", "save_image",
           "DEFAULT_MAX_PIXELS", "SketchifyError", "ImageReadError", "ImageTooLargeError",
           "ImageWriteError", "MultiFrameWarning", "MemoryLimitError", "MEMORY_MODEL", "available_memory", "hatch_tone", "prepare_image", "style_parts", "parse_overrides"]
__version__ = "0.1.0"
