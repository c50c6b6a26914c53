"""Tiled inference of the outline network (gan.predict_heads(tile=...)): the same maps as one
pass over the whole photo, in bounded memory."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gan import DEFAULT_EDGES, cached_edge_detector, predict_heads  # noqa: E402
from gan.edges.predict import TILE, TILE_MARGIN  # noqa: E402

pytestmark = pytest.mark.skipif(not DEFAULT_EDGES.exists(), reason="the shipped network is not in this checkout")


@pytest.fixture(scope="module")
def net_and_photo():
    import cv2
    from skimage import data

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    photo = cv2.resize(data.astronaut(), (531, 437), interpolation=cv2.INTER_AREA).astype(np.float32) / 255
    yield cached_edge_detector(None).net, photo
    torch.set_num_threads(n)


def test_tiles_give_the_whole_pass_maps(net_and_photo):
    net, photo = net_and_photo
    whole = predict_heads(net, photo, tile=0)
    tiled = predict_heads(net, photo, tile=200, margin=TILE_MARGIN)  # 3 x 3 tiles, uneven last ones
    assert set(whole) == set(tiled) == {"boundary", "lines", "tone"}
    for k in whole:
        assert tiled[k].shape == whole[k].shape == photo.shape[:2]
        err = np.abs(tiled[k] - whole[k])
        assert err.max() < 1e-4, (k, float(err.max()))
    # the seams: no step across the cut lines (x = 200, 400; y = 200, 400) beyond the map's own steps
    b = tiled["boundary"]
    steps = np.abs(np.diff(b, axis=1))
    assert steps[:, [199, 399]].max() <= steps.max()
    assert np.abs(np.diff(b, axis=1)[:, [199, 399]] - np.diff(whole["boundary"], axis=1)[:, [199, 399]]).max() < 1e-4


def test_without_margin_the_tiles_differ_so_the_margin_matters(net_and_photo):
    net, photo = net_and_photo
    whole = predict_heads(net, photo, want=("boundary",), tile=0)["boundary"]
    cut = predict_heads(net, photo, want=("boundary",), tile=200, margin=0)["boundary"]
    assert np.abs(cut - whole).max() > 1e-3
    assert np.abs(cut[:, 190:210] - whole[:, 190:210]).max() > np.abs(cut[:, 90:110] - whole[:, 90:110]).max()


def test_the_default_runs_small_photos_whole_and_multiscale_tiles(net_and_photo):
    net, photo = net_and_photo
    assert TILE >= 512 and TILE_MARGIN % 8 == 0
    default = predict_heads(net, photo, want=("boundary",))["boundary"]
    whole = predict_heads(net, photo, want=("boundary",), tile=0)["boundary"]
    assert np.array_equal(default, whole)
    ms_whole = predict_heads(net, photo, scales=(0.5, 1.0), want=("boundary",), tile=0)["boundary"]
    ms_tiled = predict_heads(net, photo, scales=(0.5, 1.0), want=("boundary",), tile=256)["boundary"]
    assert np.abs(ms_tiled - ms_whole).max() < 1e-4


@pytest.mark.parametrize("bad", [-1, 1.5, "big"])
def test_a_nonsense_tile_is_refused(net_and_photo, bad):
    net, photo = net_and_photo
    with pytest.raises((ValueError, TypeError), match="tile"):
        predict_heads(net, photo[:32, :32], tile=bad)
