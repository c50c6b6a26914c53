"""The drawing's own labelling, hysteresis and distance along the line give scikit-image's
results (the drawing imports neither scikit-image nor SciPy, 0.5 s of a fresh process)."""

from __future__ import annotations

import subprocess
import sys

import cv2
import numpy as np
import pytest

from filters import hysteresis
from filters._lines import _distance_to_end, _endpoints, _label, thin


def _soft(seed, shape=(70, 90)):
    rng = np.random.default_rng(seed)
    m = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 1.5)
    return (m - m.min()) / (m.max() - m.min())


@pytest.mark.parametrize("seed", range(6))
def test_hysteresis_is_scikit_images(seed):
    from skimage.filters import apply_hysteresis_threshold

    m = _soft(seed)
    for low, high in ((0.3, 0.6), (0.45, 0.5), (0.6, 0.4), (0.0, 0.99)):
        assert np.array_equal(hysteresis(m, low, high), apply_hysteresis_threshold(m, low, high))


@pytest.mark.parametrize("connectivity", (4, 8))
def test_labels_give_scikit_images_pieces(connectivity):
    from skimage.measure import label

    m = _soft(3) > 0.55
    ours, theirs = _label(m, connectivity), label(m, connectivity=connectivity // 4)
    assert ours.max() == theirs.max()
    pairs = set(zip(ours[m].tolist(), theirs[m].tolist()))
    assert len(pairs) == ours.max()  # one to one
    assert np.array_equal(ours == 0, ~m)


@pytest.mark.parametrize("seed", range(6))
def test_distance_along_the_line_is_scikit_images_geodesic(seed):
    from skimage.graph import MCP_Geometric

    skel = thin(_soft(seed) > 0.55)

    ends = _endpoints(skel)
    assert len(ends)
    cost = np.where(skel, 1.0, np.inf)
    ref, _ = MCP_Geometric(cost, fully_connected=True).find_costs([tuple(e) for e in ends])
    ref = np.where(skel, ref, np.inf)
    full = _distance_to_end(skel)
    assert np.allclose(np.nan_to_num(full, posinf=-1), np.nan_to_num(ref, posinf=-1))
    for limit in (3.0, 6.0, 17.5):
        d = _distance_to_end(skel, limit)
        near = ref < limit
        assert np.allclose(d[near], ref[near])
        assert (d[skel & ~near] >= limit).all()


def test_closed_loop_has_no_end():
    ring = np.zeros((40, 40), np.uint8)
    cv2.circle(ring, (20, 20), 12, 1, 1)
    skel = thin(ring.astype(bool))
    assert np.isinf(_distance_to_end(skel, 6.0)).all()


def test_the_learned_drawing_imports_neither_scikit_image_nor_scipy():
    code = ("import sys, numpy as np; from filters import draw_lines; "
            "m = np.zeros((64, 64), np.float32); m[10:50, 30] = 0.9; m[30, 5:60] = 0.5; "
            "draw_lines(m); draw_lines(m, render='disc'); draw_lines(m, nms='gradient'); "
            "bad = [k for k in sys.modules if k.split('.')[0] in ('skimage', 'scipy')]; "
            "print(bad); sys.exit(bool(bad))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
