"""Checks every Stage A filter shares: shape, dtype, range, bad input."""

import numpy as np
import pytest

import filters

INK_FILTERS = {
    "xdog": lambda im, **k: filters.xdog(im, **k),
    "fdog": lambda im, **k: filters.fdog(im, **k),
    "canny": lambda im, **k: filters.canny(im, **k),
    "sobel": lambda im, **k: filters.sobel(im, **k)[0],
    "tone_map": lambda im, **k: filters.tone_map(im, **k),
    "pencil": lambda im, **k: filters.pencil(im, **k),
}


@pytest.mark.parametrize("name", INK_FILTERS)
@pytest.mark.parametrize("gray", [True, False])
def test_shape_dtype_range(name, gray, photo):
    img = photo.mean(-1) if gray else photo
    out = INK_FILTERS[name](img)
    assert out.shape == photo.shape[:2]
    assert out.dtype == np.float32
    assert np.isfinite(out).all()
    assert out.min() >= 0.0 and out.max() <= 1.0


@pytest.mark.parametrize("name", INK_FILTERS)
def test_flat_image_gives_no_lines(name):
    img = np.full((40, 50, 3), 0.9, np.float32)
    out = INK_FILTERS[name](img)
    if name == "tone_map" or name == "pencil":
        assert np.ptp(out) < 0.6  # uniform tone (pencil has texture), no structure
    else:
        assert out.max() < 0.05


@pytest.mark.parametrize("name", INK_FILTERS)
@pytest.mark.parametrize(
    "bad, exc",
    [
        (np.zeros((4, 4), np.uint8), TypeError),
        (np.zeros((4, 4, 2), np.float32), ValueError),
        (np.zeros((0, 4), np.float32), ValueError),
        (np.full((4, 4), 2.0, np.float32), ValueError),
        (np.full((4, 4), np.nan, np.float32), ValueError),
        ([[0.0, 1.0]], TypeError),
    ],
)
def test_bad_input(name, bad, exc):
    with pytest.raises(exc):
        INK_FILTERS[name](bad)


@pytest.mark.parametrize("name", INK_FILTERS)
def test_tiny_images(name):
    for shape in [(1, 1), (2, 3), (1, 7, 3)]:
        out = INK_FILTERS[name](np.full(shape, 0.5, np.float32))
        assert out.shape == shape[:2]


def test_float64_input_accepted(photo):
    a = filters.xdog(photo.astype(np.float64))
    b = filters.xdog(photo)
    np.testing.assert_allclose(a, b, atol=1e-5)
