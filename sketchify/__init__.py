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
from ._styles import DEFAULT_REFINE_STEPS, STYLES, Style, default_style, get_style, parse_overrides
from ._options import PaperOptions, TraceOptions
from ._vector import hatch_tone, prepare_image, save_svg, style_parts, trace, vectorize

__all__ = ["sketch", "Sketch", "batch", "BatchReport", "vectorize", "TraceOptions", "PaperOptions", "trace", "save_svg", "paint", "Painting", "save_painting", "STYLES", "DEFAULT_REFINE_STEPS", "default_style", "Style", "get_style", "load_image", "save_image",
           "DEFAULT_MAX_PIXELS", "SketchifyError", "ImageReadError", "ImageTooLargeError",
           "ImageWriteError", "MultiFrameWarning", "MemoryLimitError", "MEMORY_MODEL", "available_memory", "hatch_tone", "prepare_image", "style_parts", "parse_overrides"]
__version__ = "0.1.0"

#: names imported on first use (PEP 562): a single sketch's process does not pay for the
#: painter's and the batch runner's imports
_LAZY = {"paint": "._paint", "Painting": "._paint", "save_painting": "._paint",
         "batch": "._batch", "BatchReport": "._batch"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
