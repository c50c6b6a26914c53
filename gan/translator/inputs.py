"""The network input: the photo plus the Stage A structure maps (edge maps E, tone map T)."""

from __future__ import annotations

import numpy as np

import filters
import sketchcore.checks

__all__ = ["stage_a_maps", "make_input", "input_channels", "STAGE_A_MAPS"]

#: the Stage A maps stacked after the photo, in order
STAGE_A_MAPS = ("sobel_fine", "sobel_coarse", "canny", "xdog", "tone")


def stage_a_maps(image: np.ndarray) -> np.ndarray:
    """(len(STAGE_A_MAPS), H, W) float32 in [0, 1]: Sobel magnitude at sigma 1.5 and 3 px,
    Canny edge strength (sigma 2), soft XDoG ink and the tone map (ink), from ``filters``."""
    img = sketchcore.checks.check_image(image)
    maps = [
        filters.sobel(img, sigma=1.5)[0],
        filters.sobel(img, sigma=3.0)[0],
        filters.canny(img, sigma=2.0, output="strength"),
        filters.xdog(img, sigma=1.0, threshold="soft"),
        filters.tone_map(img),
    ]
    return np.clip(np.stack(maps), 0, 1).astype(np.float32)


def input_channels(use_stage_a: bool = True) -> int:
    return 3 + (len(STAGE_A_MAPS) if use_stage_a else 0)


def make_input(image: np.ndarray, use_stage_a: bool = True) -> np.ndarray:
    """(C, H, W) float32: RGB photo channels, then (optionally) :func:`stage_a_maps`."""
    img = sketchcore.checks.check_image(image)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    rgb = np.transpose(img[..., :3], (2, 0, 1)).astype(np.float32)
    if not use_stage_a:
        return np.ascontiguousarray(rgb)
    return np.concatenate([rgb, stage_a_maps(img)], 0)
