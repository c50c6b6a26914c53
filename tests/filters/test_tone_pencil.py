import numpy as np
import pytest

import filters


def test_tone_map_levels():
    ramp = np.tile(np.linspace(0, 1, 200, dtype=np.float32), (10, 1))
    t = filters.tone_map(ramp, levels=3, softness=0, smoothing="none")
    assert set(np.round(np.unique(t), 4)) == {0.0, 0.5, 1.0}
    assert t[0, 0] == 1.0 and t[0, -1] == 0.0  # dark photo = much ink


def test_tone_map_soft_is_monotone_and_continuous():
    ramp = np.tile(np.linspace(0, 1, 500, dtype=np.float32), (4, 1))
    t = filters.tone_map(ramp, levels=4, softness=0.2, smoothing="none")[0]
    assert np.all(np.diff(t) <= 1e-6)
    assert np.max(np.abs(np.diff(t))) < 0.05


@pytest.mark.parametrize("smoothing", ["guided", "bilateral"])
def test_tone_map_edge_preserving(smoothing):
    img = np.ones((40, 40), np.float32) * 0.9
    img[:, 20:] = 0.1
    t = filters.tone_map(img, smoothing=smoothing, levels=0, radius=6)
    assert t[20, 17] < 0.2 and t[20, 22] > 0.8  # the step survives smoothing


def test_guided_filter_constant():
    a = np.full((20, 20), 0.3, np.float32)
    np.testing.assert_allclose(filters.guided_filter(a, a), a, atol=1e-5)


@pytest.mark.parametrize("kw", [dict(levels=1), dict(smoothing="median"), dict(gamma=0), dict(radius=0)])
def test_tone_map_bad(kw):
    with pytest.raises(ValueError):
        filters.tone_map(np.zeros((8, 8), np.float32), **kw)


def test_pencil_tone_histogram():
    p = filters.pencil_tone_histogram()
    assert p.shape == (256,) and p.sum() == pytest.approx(1.0)
    assert p[255] > p[200]  # the bright Laplacian peak at white
    with pytest.raises(ValueError):
        filters.pencil_tone_histogram(weights=(1, -1, 1))


def test_pencil_texture_reproducible():
    a = filters.pencil_texture((50, 60), rng=3)
    b = filters.pencil_texture((50, 60), rng=3)
    c = filters.pencil_texture((50, 60), rng=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert 0 < a.min() and a.max() < 1
    # streaks: neighbours along the hatching direction correlate more than across it
    t = filters.pencil_texture((200, 200), rng=0, angle=0.0) - 0.5
    along = np.mean(t[:, 1:] * t[:, :-1])
    across = np.mean(t[1:, :] * t[:-1, :])
    assert along > across


def test_pencil_line_kernels():
    from filters._pencil import line_kernels

    ks = line_kernels(9, 4)
    assert len(ks) == 4 and all(k.shape == (9, 9) for k in ks)
    assert all(abs(k.sum() - 1) < 1e-5 for k in ks)
    assert ks[0][4].sum() > 0.9  # direction 0 is the horizontal line


def test_pencil_dark_region_gets_tone(square):
    ink, strokes, tone = filters.pencil(square, return_parts=True)
    assert tone[32, 32] > tone[3, 3]
    assert strokes[16, 32] > strokes[32, 32]
    assert ink[32, 32] > 0.3 and ink[3, 3] < 0.3


def test_pencil_reproducible(photo):
    np.testing.assert_array_equal(filters.pencil(photo, rng=1), filters.pencil(photo, rng=1))


@pytest.mark.parametrize("kw", [dict(kernel_fraction=0), dict(directions=1), dict(texture_lambda=0)])
def test_pencil_bad(square, kw):
    with pytest.raises(ValueError):
        filters.pencil(square, **kw)
