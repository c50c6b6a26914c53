"""A tiny BSDS500-layout data set: two photos with one horizontal boundary each."""

import numpy as np
import pytest
import scipy.io

from sketchify import save_image


def _gt_struct(boundaries):
    dt = np.dtype([("Segmentation", "O"), ("Boundaries", "O")])
    gt = np.empty((1, len(boundaries)), dtype=object)
    for j, b in enumerate(boundaries):
        s = np.zeros((1, 1), dtype=dt)
        s[0, 0]["Segmentation"] = (b.cumsum(0) > 0).astype(np.uint16) + 1
        s[0, 0]["Boundaries"] = b.astype(np.uint8)
        gt[0, j] = s
    return gt


@pytest.fixture
def tiny_bsds(tmp_path):
    root = tmp_path / "bsds"
    (root / "images" / "val").mkdir(parents=True)
    (root / "groundTruth" / "val").mkdir(parents=True)
    for i in range(2):
        img = np.ones((150, 200, 3), np.float32)  # diagonal 250: tolerance 1.9 px
        y0 = 60 + 5 * i
        img[y0:, :] = 0.2  # one horizontal boundary
        save_image(root / "images" / "val" / f"{i:03d}.jpg", img)
        b = np.zeros((150, 200), np.uint8)
        b[y0, :] = 1
        scipy.io.savemat(root / "groundTruth" / "val" / f"{i:03d}.mat",
                         {"groundTruth": _gt_struct([b, b])})
    return root
