"""Every head's map of a photo from any backend's network pass: scales, padding, tiles.

The outline network's maps are computed the same way whichever runtime runs the network
(PyTorch, :func:`gan.predict_heads`; ONNX Runtime, :class:`gan.OnnxEdgeDetector`): the photo
is scaled, padded to at least 8 px a side, run whole or in overlapping tiles, cropped back and
resized to the photo. Only the pass itself differs: ``run(image, want)`` takes a float32
(h, w, 3) image and a tuple of head names and returns ``{head: probability (h, w) float32}``.

No torch here: the ONNX path imports this module without it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["heads_of", "runs_whole", "tiled", "TILE", "TILE_MARGIN", "WHOLE_PIXELS", "HEADS"]

#: the heads the outline network may have, in the order of its outputs
HEADS = ("boundary", "lines", "tone")

#: the overlap (px) around each tile of :func:`tiled`: the shipped network's boundary logits
#: move by under 1e-4 beyond 146 px from a changed pixel (its tone 82, its lines 88; measured
#: with a one-pixel change on a photo), so a tile's centre sees all it would see in the whole
#: photo
TILE_MARGIN = 160
#: the tile side (px, the part kept of each tile) for photos too large to run whole: about
#: 0.6 GB of activations per tile with its margins (1,344 px square), so a 12 MP photo runs
#: in bounded memory
TILE = 1024
#: photos of at most this many pixels (per scale) run whole: the CLI's default working size,
#: 1600 x 1200 = 1.92 MP, in tiles would cost about 1.5x the network time (the margins), and
#: whole it needs about 0.7 GB
WHOLE_PIXELS = 2_100_000


def tiled(run, im: np.ndarray, want, tile: int, margin: int, stride: int) -> dict:
    """``run`` over tiles of ``tile`` px kept (plus ``margin`` px of context each side),
    stitched: the tiles start on multiples of the network's coarsest ``stride``, so that every
    stage pools the same pixels as in a whole-photo pass, and the whole photo's own border is
    each border tile's border; away from a tile's cut the result is the whole pass's (to the
    network's receptive field: :data:`TILE_MARGIN`)."""
    tile = max(stride, tile // stride * stride)
    margin = -(-margin // stride) * stride
    h, w = im.shape[:2]
    out: dict = {}
    for y0 in range(0, h, tile):
        for x0 in range(0, w, tile):
            ya, xa = max(0, y0 - margin), max(0, x0 - margin)
            yb, xb = min(h, y0 + tile + margin), min(w, x0 + tile + margin)
            ye, xe = min(h, y0 + tile), min(w, x0 + tile)
            for k, v in run(im[ya:yb, xa:xb], want).items():
                if k not in out:
                    out[k] = np.empty((h, w), dtype=v.dtype)
                out[k][y0:ye, x0:xe] = v[y0 - ya: ye - ya, x0 - xa: xe - xa]
    return out


def runs_whole(shape, tile: int | None, margin: int) -> bool:
    """Whether :func:`heads_of` runs one pass over an image of ``shape``: ``tile=0``, an image
    no wider and taller than one tile, or (``tile=None``) at most :data:`WHOLE_PIXELS` pixels
    or one :data:`TILE` tile with its margins."""
    t = TILE if tile is None else tile
    if t == 0 or max(shape[:2]) <= t:
        return True
    return tile is None and shape[0] * shape[1] <= max(WHOLE_PIXELS, (t + 2 * margin) ** 2)


def heads_of(run, image: np.ndarray, scales=(1.0,), *, want=HEADS, tile: int | None = None,
             margin: int = TILE_MARGIN, stride: int = 8) -> dict:
    """Every head's map in ``want``, (H, W) float32 in [0, 1], of a float32 RGB [0, 1] photo
    (H, W, 3) through the pass ``run`` (see the module docstring), one pass per scale: the
    boundary and line maps averaged over ``scales``, the tone at scale 1 (or the first scale).
    ``tile``: as :func:`gan.predict_heads`; ``stride``: the network's coarsest stride (the
    tiles start on its multiples)."""
    import cv2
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
        want_here = tuple(k for k in want if k != "tone" or float(s) == tone_scale)
        if not want_here:
            continue
        if runs_whole(im.shape, tile, margin):
            out = run(im, want_here)
        else:
            out = tiled(run, im, want_here, TILE if tile is None else tile, margin, stride)
        for k, p in out.items():
            if k not in want_here:
                continue
            p = p[: size[1], : size[0]]
            if p.shape != (h, w):
                p = cv2.resize(p, (w, h), interpolation=cv2.INTER_LINEAR)
            if k == "tone":
                acc[k] = p.astype(np.float32)
            else:
                acc[k] = acc.get(k, 0) + p / len(scales)
    return {k: np.asarray(v, np.float32) for k, v in acc.items()}
