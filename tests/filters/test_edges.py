import numpy as np
import pytest

import filters


def test_sobel_known_values():
    img = np.zeros((16, 16), np.float32)
    img[:, 8:] = 1.0
    mag, ang = filters.sobel(img, normalize="none")
    assert mag[8, 7] == pytest.approx(0.5)  # (1 + 2 + 1) / 8 for a unit step
    assert mag[8, 2] == 0.0
    assert ang[8, 7] == pytest.approx(0.0)
    mag, ang = filters.sobel(img.T)
    assert ang[7, 8] == pytest.approx(np.pi / 2)  # gradient points down (+y)
    assert mag.max() == pytest.approx(1.0)


def test_canny_on_square(square):
    e = filters.canny(square, sigma=1.0)
    assert set(np.unique(e)) <= {0.0, 1.0}
    assert e[14:19, 32].any() and not e[30:34, 30:34].any()
    s = filters.canny(square, sigma=1.0, output="strength")
    assert ((s > 0) == (e > 0)).all() and s.max() == pytest.approx(1.0)


def test_canny_explicit_thresholds(square):
    none = filters.canny(square, low=10.0, high=20.0)
    assert none.sum() == 0
    with pytest.raises(ValueError):
        filters.canny(square, low=0.2, high=0.1)
    with pytest.raises(ValueError):
        filters.canny(square, low=0.1)


def test_canny_adapts_to_contrast(square):
    low_contrast = 0.5 + 0.1 * (square - 0.5)
    assert filters.canny(low_contrast).sum() > 0


@pytest.mark.parametrize("kw", [dict(sigma=0), dict(high_quantile=1.0), dict(low_ratio=0),
                                dict(output="soft")])
def test_canny_bad_params(square, kw):
    with pytest.raises(ValueError):
        filters.canny(square, **kw)


def test_sobel_bad_params(square):
    with pytest.raises(ValueError):
        filters.sobel(square, normalize="l2")
    with pytest.raises(ValueError):
        filters.sobel(square, sigma=-1)
