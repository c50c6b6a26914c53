"""The shared low layer: what every stage needs and nothing stage-specific.

* :mod:`sketchcore.io` — safe image I/O into the array contract (float32 RGB/gray in [0, 1]),
  atomic writes (temporary file beside the target, fsync, rename), protected inputs;
* :mod:`sketchcore.checks` — the guard clauses (ranges, ints, options, seeds, images) whose
  messages name the parameter, the expected range and the value;
* :mod:`sketchcore.errors` — one family of exceptions (:class:`SketchifyError`);
* :mod:`sketchcore.photo` — the one image preparation (path or array in, the working photo
  out: validated, composited on white, resized, its memory checked) every entry point uses;
* :mod:`sketchcore.memory` — the memory model (bytes a stage needs per pixel, measured) and the
  check against the memory the machine can give;
* :mod:`sketchcore.lazy` — the one lazy-import mechanism (names a package imports on first use);
* :mod:`sketchcore.metrics` — scores several layers need (the CUFS edge F);
* :mod:`sketchcore.sheets` — labelled contact sheets.

It imports nothing of this project's: ``filters``, ``vectorize``, ``gan``, ``sketchify`` and
``evaluation`` all build on it (see "How the code is laid out" in the README).
"""

from .errors import (ImageReadError, ImageTooLargeError, ImageWriteError, MemoryLimitError, MultiFrameWarning,
                     SketchifyError)
from .io import (DEFAULT_MAX_PIXELS, IMAGE_EXTENSIONS, atomic_write, atomic_write_bytes, atomic_write_text,
                 input_byte_limit, load_image, refuse_protected, resize_max_side, save_image)
from .memory import MEMORY_MODEL, available_memory, check_memory, estimate_bytes
from .photo import Prepared, check_image_array, check_stage_memory, composite_on_white, prepare_image
from .sheets import contact_sheet, stack_rows

__all__ = ["SketchifyError", "ImageReadError", "ImageTooLargeError", "ImageWriteError", "MultiFrameWarning",
           "MemoryLimitError", "MEMORY_MODEL", "available_memory", "check_memory", "estimate_bytes",
           "DEFAULT_MAX_PIXELS", "IMAGE_EXTENSIONS", "load_image", "save_image", "resize_max_side",
           "input_byte_limit", "atomic_write", "atomic_write_bytes", "atomic_write_text", "refuse_protected",
           "contact_sheet", "stack_rows", "prepare_image", "Prepared", "check_image_array",
           "check_stage_memory", "composite_on_white"]
