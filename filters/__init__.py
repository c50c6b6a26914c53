"""Stage A of Sketchify: classical structure priors (line and tone maps) from photos.

Every filter takes a float32 image in [0, 1] — (H, W) gray or (H, W, 3) RGB — as its first
positional argument, keyword-only parameters after it, and returns an *ink* map in [0, 1]
(1 = full ink) unless its docstring says otherwise. Edge maps can be thinned
(:func:`thin_edges`) and a DoG line moved back onto its boundary (:func:`recenter_edges`).
The torch versions used for training (``xdog_torch`` / ``XDoG``, ``sobel_torch`` / ``Sobel``,
``rgb_to_luma``) are names of this package too, imported on first use (they need torch and
kornia): ``from filters import XDoG``; they stay out of ``__all__`` so that
``from filters import *`` does not need torch.
"""

from sketchcore.lazy import lazy_exports


from ._edgemaps import dog_edge_strength, dog_line_offset, nms_ridge, recenter_edges, ridge_orientation, thin_edges
from ._edges import canny, sobel
from ._fdog import edge_tangent_flow, fdog, structure_tensor_flow
from ._faces import find_faces
from ._lines import draw_lines, drop_short, hysteresis, link_gaps, pen_lines
from ._pencil import graphite, pencil, pencil_texture, pencil_tone_histogram
from ._tone import guided_filter, tone_map
from ._xdog import dog, xdog

__all__ = [
    "xdog", "dog", "fdog", "edge_tangent_flow", "structure_tensor_flow", "canny", "sobel", "tone_map", "guided_filter",
    "pencil", "pencil_texture", "pencil_tone_histogram", "graphite",
    "thin_edges", "nms_ridge", "ridge_orientation", "dog_line_offset", "dog_edge_strength", "recenter_edges", "draw_lines", "find_faces", "link_gaps", "drop_short", "pen_lines", "hysteresis",
]

_TORCH_NAMES = {"xdog_torch", "XDoG", "sobel_torch", "Sobel", "rgb_to_luma"}


# lazy: importing filters must not import torch
__getattr__, __dir__ = lazy_exports(__name__, {name: "_torch" for name in _TORCH_NAMES})
