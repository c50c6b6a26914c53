"""The demo: a sample photo that scikit-image ships, sketched in every style, and a gallery."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ._api import sketch
from sketchcore import contact_sheet, save_image, stack_rows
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
