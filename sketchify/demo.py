"""The demo: a sample photo that scikit-image ships, sketched in every style, and a gallery."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._api import sketch
from ._io import save_image
from ._styles import STYLES

__all__ = ["sample_photo", "run_demo", "contact_sheet", "stack_rows"]

SAMPLES = ("astronaut", "chelsea", "coffee", "rocket", "camera", "immunohistochemistry")


def sample_photo(name: str = "astronaut") -> np.ndarray:
    """A photo bundled with scikit-image (works offline), as float32 RGB in [0, 1]."""
    from skimage import data

    if name not in SAMPLES:
        raise ValueError(f"photo must be one of {', '.join(map(repr, SAMPLES))}, got {name!r}")
    img = getattr(data, name)()
    img = img.astype(np.float32) / 255.0
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    return img[..., :3]


def contact_sheet(tiles, labels, *, height: int = 320, pad: int = 8, max_aspect: float = 4.0) -> np.ndarray:
    """Tiles side by side, each fitted into a ``height`` x ``max_aspect * height`` cell (so a
    panorama or a 1-pixel strip cannot blow the sheet up), with a label under each; RGB float32."""
    import cv2

    if height < 8 or not (max_aspect >= 0.25):
        raise ValueError(f"height must be >= 8 and max_aspect >= 0.25, got {height}, {max_aspect}")
    max_w = int(round(height * max_aspect))
    cells = []
    for t, lab in zip(tiles, labels):
        t = np.asarray(t, np.float32)
        if t.ndim == 2:
            t = np.repeat(t[..., None], 3, axis=2)
        s = min(height / t.shape[0], max_w / t.shape[1])
        size = (min(max_w, max(1, round(t.shape[1] * s))), min(height, max(1, round(t.shape[0] * s))))
        interp = cv2.INTER_AREA if s < 1 else cv2.INTER_NEAREST
        t = cv2.resize(t, size, interpolation=interp).reshape(size[1], size[0], 3)
        if t.shape[0] < height:  # centre a wide, short tile on paper
            top = (height - t.shape[0]) // 2
            t = np.pad(t, ((top, height - t.shape[0] - top), (0, 0), (0, 0)), constant_values=1.0)
        w = max(t.shape[1], 60)
        if t.shape[1] < w:
            t = np.pad(t, ((0, 0), (0, w - t.shape[1]), (0, 0)), constant_values=1.0)
        band = np.full((28, w, 3), 255, np.uint8)
        cv2.putText(band, lab, (6, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
        cells.append(np.concatenate([t, band.astype(np.float32) / 255.0], axis=0))
    gap = np.ones((height + 28, pad, 3), np.float32)
    row = [gap]
    for c in cells:
        row += [c, gap]
    return np.concatenate(row, axis=1)


def stack_rows(rows, *, gap: int = 8) -> np.ndarray:
    """Contact-sheet rows one under another, right-padded with paper to the widest."""
    w = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, gap), (0, w - r.shape[1]), (0, 0)), constant_values=1.0) for r in rows]
    return np.concatenate(rows, axis=0)


def run_demo(out_dir="sketchify-demo", *, photo: str = "astronaut", styles=None) -> list[Path]:
    """Write the photo, its sketch in every style, and ``gallery.png``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    img = sample_photo(photo)
    names = list(styles or STYLES)
    paths = [save_image(out / f"{photo}.png", img)]
    tiles, labels = [img], ["photo"]
    for name in names:
        res = sketch(img, style=name)
        paths.append(save_image(out / f"{photo}_{name}.png", res.rendered))
        tiles.append(res.rendered)
        labels.append(name)
    paths.append(save_image(out / "gallery.png", contact_sheet(tiles, labels)))
    return paths
