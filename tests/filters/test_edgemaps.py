"""Edge-map post-processing: thinning (NMS) and recentring DoG lines onto their boundary."""

import numpy as np
import pytest

import filters


def test_thin_edges_keeps_the_ridge_only():
    s = np.zeros((9, 12), np.float32)
    s[:, 4:7] = [0.5, 1.0, 0.5]
    t = filters.thin_edges(s)
    assert t.dtype == np.float32 and t.shape == s.shape
    assert (t[:, 5] == 1.0).all() and t[:, [4, 6]].sum() == 0
    assert filters.thin_edges(s.T)[5].tolist() == [1.0] * 9  # the same across a horizontal ridge


def test_thin_edges_known_values_and_diagonal():
    rng = np.random.default_rng(0)
    s = rng.random((20, 20)).astype(np.float32)
    t = filters.thin_edges(s)
    assert ((t == 0) | (t == s)).all() and 0 < (t > 0).mean() < 1
    d = np.clip(1 - np.abs(np.subtract.outer(np.arange(16), np.arange(16))) / 2, 0, 1).astype(np.float32)
    td = filters.thin_edges(d)
    assert (np.diag(td) == 1).all() and td[np.eye(16) == 0].max() < 1  # only the diagonal ridge survives


def test_dog_line_offset_grows_with_scale():
    a = filters.dog_line_offset(0, 1.0, 0.99)
    assert 0.5 < a < filters.dog_line_offset(2.0, 1.0, 0.99) < 5
    assert filters.dog_line_offset(0, 2.0, 0.99) > a


def test_recenter_moves_a_dog_line_onto_the_step():
    img = np.ones((40, 60), np.float32)
    img[:, 30:] = 0.2  # a vertical step, dark on the right
    sigma = 2.0
    s = filters.dog_edge_strength(img, sigma=sigma)
    assert s.dtype == np.float32 and s.min() >= 0
    line = int(np.argmax(s[20]))
    assert line >= 30  # drawn on the dark side
    r = filters.recenter_edges(s, img, offset=filters.dog_line_offset(0.0, sigma, 1.0), sigma=sigma)
    assert r.shape == img.shape and abs(int(np.argmax(r[20])) - 29.5) < abs(line - 29.5)


def test_dog_edge_strength_checks_its_image():
    with pytest.raises(ValueError):
        filters.dog_edge_strength(np.full((8, 8), 2.0, np.float32), sigma=1.0)


def test_thin_edges_checks_its_input():
    with pytest.raises(ValueError, match="strength"):
        filters.thin_edges(np.zeros((4, 4, 3), np.float32))
    with pytest.raises(ValueError, match="sigma"):
        filters.thin_edges(np.zeros((4, 4), np.float32), sigma=0)
