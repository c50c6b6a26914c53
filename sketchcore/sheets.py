"""Contact sheets: labelled tiles side by side, rows one under another (float32 RGB in [0, 1])."""

from __future__ import annotations

import numpy as np

__all__ = ["contact_sheet", "stack_rows"]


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
