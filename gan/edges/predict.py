"""The outline network on photos: every head's map (:func:`predict_heads`), the boundary map
alone (:func:`predict_edges`, several scales averaged), boundary and tone
(:func:`predict_sketch`), and :class:`EdgeDetector`, a loaded checkpoint ready for photos."""

from __future__ import annotations

import torch

from .checkpoint import DEFAULT_EDGES, load_edges
from .network import PiDiNet

__all__ = ["predict_edges", "predict_sketch", "predict_heads", "EdgeDetector", "cached_edge_detector", "TILE",
           "TILE_MARGIN"]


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


#: the overlap (px) around each tile of :func:`predict_heads`: the shipped network's boundary
#: logits move by under 1e-4 beyond 146 px from a changed pixel (its tone 82, its lines 88;
#: measured with a one-pixel change on a photo), so a tile's centre sees all it would see in
#: the whole photo
TILE_MARGIN = 160
#: the tile side (px, the part kept of each tile) for photos too large to run whole: about
#: 0.6 GB of activations per tile with its margins (1,344 px square), so a 12 MP photo runs
#: in bounded memory
TILE = 1024
#: photos of at most this many pixels (per scale) run whole: the CLI's default working size,
#: 1600 x 1200 = 1.92 MP, in tiles would cost about 1.5x the network time (the margins), and
#: whole it needs about 0.7 GB
WHOLE_PIXELS = 2_100_000


def _pass(net, im, want):
    """Logits of one network pass over a (h, w, 3) float32 image."""
    return net.heads(_as_input(im), want=tuple(want))


def _tiled_pass(net, im, want, tile: int, margin: int) -> dict:
    """:func:`_pass` over tiles of ``tile`` px kept (plus ``margin`` px of context each side),
    stitched: the tiles start on multiples of the network's coarsest stride, so that every
    stage pools the same pixels as in a whole-photo pass, and the whole photo's own border is
    each border tile's border; away from a tile's cut the result is the whole pass's (to the
    network's receptive field: :data:`TILE_MARGIN`)."""
    stride = 2 ** (int(getattr(net, "stages", 4)) - 1)
    tile = max(stride, tile // stride * stride)
    margin = -(-margin // stride) * stride
    h, w = im.shape[:2]
    out: dict = {}
    for y0 in range(0, h, tile):
        for x0 in range(0, w, tile):
            ya, xa = max(0, y0 - margin), max(0, x0 - margin)
            yb, xb = min(h, y0 + tile + margin), min(w, x0 + tile + margin)
            ye, xe = min(h, y0 + tile), min(w, x0 + tile)
            for k, v in _pass(net, im[ya:yb, xa:xb], want).items():
                if k not in out:
                    out[k] = torch.empty((1, 1, h, w), dtype=v.dtype)
                out[k][..., y0:ye, x0:xe] = v[..., y0 - ya: ye - ya, x0 - xa: xe - xa]
    return out


def _runs_whole(shape, tile: int | None, margin: int) -> bool:
    """Whether :func:`predict_heads` runs one pass over an image of ``shape``: ``tile=0``, an
    image no wider and taller than one tile, or (``tile=None``) at most :data:`WHOLE_PIXELS`
    pixels or one :data:`TILE` tile with its margins."""
    t = TILE if tile is None else tile
    if t == 0 or max(shape[:2]) <= t:
        return True
    return tile is None and shape[0] * shape[1] <= max(WHOLE_PIXELS, (t + 2 * margin) ** 2)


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
    0: never tile."""
    import cv2
    import numpy as np
    from sketchcore.checks import check_int

    h, w = image.shape[:2]
    acc: dict = {}
    tone_scale = 1.0 if 1.0 in tuple(float(s) for s in scales) else float(scales[0])
    if tile is not None:
        tile = check_int(tile, "tile", 0)
    margin = check_int(margin, "margin", 0)
    for s in scales:
        if not (0.1 <= float(s) <= 4):
            raise ValueError(f"scales must be in [0.1, 4], got {s!r}")
        size = (max(1, round(w * s)), max(1, round(h * s)))
        im = image if s == 1 else cv2.resize(image, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
        if im.ndim == 2:
            im = im[..., None]
        ph, pw = max(0, 8 - im.shape[0]), max(0, 8 - im.shape[1])
        if ph or pw:
            im = np.pad(im, ((0, ph), (0, pw), (0, 0)), mode="edge")
        whole = _runs_whole(im.shape, tile, margin)
        out = _pass(net, im, want) if whole else _tiled_pass(net, im, want, TILE if tile is None else tile, margin)
        for k, v in out.items():
            if k not in want or (k == "tone" and float(s) != tone_scale):
                continue
            p = torch.sigmoid(v)[0, 0].contiguous().numpy()[: size[1], : size[0]]
            if p.shape != (h, w):
                p = cv2.resize(p, (w, h), interpolation=cv2.INTER_LINEAR)
            if k == "tone":
                acc[k] = p.astype(np.float32)
            else:
                acc[k] = acc.get(k, 0) + p / len(scales)
    return {k: np.asarray(v, np.float32) for k, v in acc.items()}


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
