"""The outline network on photos: every head's map (:func:`predict_heads`), the boundary map
alone (:func:`predict_edges`, several scales averaged), boundary and tone
(:func:`predict_sketch`), and :class:`EdgeDetector`, a loaded checkpoint ready for photos."""

from __future__ import annotations

import torch

from .checkpoint import DEFAULT_EDGES, load_edges
from .heads import TILE, TILE_MARGIN, WHOLE_PIXELS, heads_of
from .network import PiDiNet

__all__ = ["predict_edges", "predict_sketch", "predict_heads", "EdgeDetector", "cached_edge_detector", "TILE",
           "TILE_MARGIN", "WHOLE_PIXELS"]


@torch.no_grad()
def predict_edges(net: PiDiNet, image, scales=(1.0,)):
    """Fused boundary probability (H, W) float32 of a float32 RGB [0, 1] photo (H, W, 3);
    several ``scales`` (e.g. ``(0.5, 1, 1.5)``) are run and averaged (multi-scale inference)."""
    import cv2
    import numpy as np

    h, w = image.shape[:2]
    acc = np.zeros((h, w), np.float32)
    for s in scales:
        if not (0.1 <= float(s) <= 4):
            raise ValueError(f"scales must be in [0.1, 4], got {s!r}")
        size = (max(8, round(w * s)), max(8, round(h * s)))
        im = image if s == 1 else cv2.resize(image, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
        p = torch.sigmoid(net(_as_input(im))[-1])[0, 0].contiguous().numpy()
        acc += p if s == 1 else cv2.resize(p, (w, h), interpolation=cv2.INTER_LINEAR)
    return acc / len(scales)


def _as_input(im):
    import numpy as np

    # channels-last: ~1.7x faster depthwise convolutions on a CPU (same numbers)
    x = torch.from_numpy(np.ascontiguousarray(im, dtype=np.float32)).permute(2, 0, 1)[None]
    return x.contiguous(memory_format=torch.channels_last)


@torch.no_grad()
def predict_sketch(net: PiDiNet, image, scales=(1.0,)):
    """(boundary probability, tone ink) (H, W) float32 of a float32 RGB [0, 1] photo: the tone
    from the network's tone head at scale 1, sharing that pass of the encoder with the outline;
    other ``scales`` add outline maps to the average (as :func:`predict_edges`)."""
    import numpy as np

    edge, tone = net.sketch(_as_input(image))
    prob = torch.sigmoid(edge)[0, 0].contiguous().numpy()
    tone = torch.sigmoid(tone)[0, 0].contiguous().numpy().astype(np.float32)
    rest = tuple(s for s in scales if s != 1)
    if len(rest) == len(tuple(scales)):  # 1 not among the scales: the outline ignores this pass
        return predict_edges(net, image, scales), tone
    if rest:
        prob = (prob + predict_edges(net, image, rest) * len(rest)) / (len(rest) + 1)
    return prob.astype(np.float32), tone


def _pass(net, im, want):
    """Logits of one network pass over a (h, w, 3) float32 image."""
    return net.heads(_as_input(im), want=tuple(want))


def _torch_run(net):
    """The pass of :func:`gan.edges.heads.heads_of` for a PyTorch network: probabilities."""

    def run(im, want):
        return {k: torch.sigmoid(v)[0, 0].contiguous().numpy() for k, v in _pass(net, im, want).items()}

    return run


@torch.no_grad()
def predict_heads(net: PiDiNet, image, scales=(1.0,), *, want=("boundary", "lines", "tone"),
                  tile: int | None = None, margin: int = TILE_MARGIN) -> dict:
    """Every head's map, (H, W) float32 in [0, 1], of a float32 RGB [0, 1] photo (H, W, 3), one
    encoder pass per scale: ``"boundary"`` (probability of an object outline), ``"lines"``
    (probability that an artist draws a line; only with a line head) and ``"tone"`` (pencil ink;
    only with a tone head, at scale 1 or the first scale). The boundary and line maps are
    averaged over ``scales``. Photos under 8 px a side are padded (edge values) for the pass.

    ``tile``: run the network on tiles of this side (px kept; ``margin`` px of context around
    each) instead of the whole photo, so that memory stays bounded at any size; the maps equal
    the whole pass's to 1e-4 (``tests/gan/test_tiled_inference.py``). None (default): tiles of
    :data:`TILE` px only where the (scaled) photo has more than :data:`WHOLE_PIXELS` pixels;
    0: never tile. The scales, padding and tiles are :func:`gan.edges.heads.heads_of`'s, shared
    with the ONNX Runtime backend (:class:`gan.OnnxEdgeDetector`)."""
    stride = 2 ** (int(getattr(net, "stages", 4)) - 1)
    return heads_of(_torch_run(net), image, scales, want=tuple(want), tile=tile, margin=margin, stride=stride)


class EdgeDetector:
    """Photo -> boundary probability with a trained :class:`PiDiNet` (folded for speed).

    Example:
        >>> import numpy as np
        >>> from gan import EdgeDetector, DEFAULT_EDGES
        >>> det = EdgeDetector() if DEFAULT_EDGES.exists() else None
        >>> det is None or det(np.full((40, 48, 3), 0.5, np.float32)).shape == (40, 48)
        True
    """

    def __init__(self, path=None):
        self.path = DEFAULT_EDGES if path is None else path
        self.net, self.meta = load_edges(self.path, fold=True)
        self.net = self.net.to(memory_format=torch.channels_last)

    def heads(self, image, *, scales=(1.0,), want=("boundary", "lines", "tone")) -> dict:
        """Every head's map from one encoder pass per scale (:func:`predict_heads`)."""
        return predict_heads(self.net, self._photo(image), scales=tuple(scales), want=tuple(want))

    @property
    def has_lines(self) -> bool:
        """Whether the checkpoint has a line head trained on artists' lines (:meth:`lines`)."""
        return self.net.line_head is not None

    @property
    def has_tone(self) -> bool:
        """Whether the checkpoint has a tone head (:meth:`sketch` needs one)."""
        return self.net.tone_head is not None

    @staticmethod
    def _photo(image):
        """The photo as every entry point prepares it (:func:`sketchcore.prepare_image`, RGB)."""
        from sketchcore.photo import prepare_image

        return prepare_image(image, mode="rgb").image

    def __call__(self, image, *, scales=(1.0,)):
        return predict_edges(self.net, self._photo(image), scales=tuple(scales))

    def sketch(self, image, *, scales=(1.0,)):
        """(boundary probability, tone ink), both (H, W) float32, from one encoder pass
        (:func:`predict_sketch`); a ValueError if the checkpoint has no tone head."""
        if not self.has_tone:
            raise ValueError(f"{self.path}: this outline checkpoint has no tone head "
                             "(train one with python -m gan.train_tone, or use tone_weight=0)")
        return predict_sketch(self.net, self._photo(image), scales=tuple(scales))


_EDGE_CACHE: dict = {}


def cached_edge_detector(path=None) -> EdgeDetector:
    """One :class:`EdgeDetector` per checkpoint per process."""
    from pathlib import Path

    key = str(DEFAULT_EDGES if path is None else Path(path).resolve())
    if key not in _EDGE_CACHE:
        _EDGE_CACHE[key] = EdgeDetector(path)
    return _EDGE_CACHE[key]
