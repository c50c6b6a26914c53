import numpy as np
import pytest

import filters


def test_known_values_step(square):
    ink = filters.xdog(square, sigma=1.0, p=20, epsilon=0.5, phi=10)
    # dark interior gets ink (XDoG fills darks), paper stays clean far from the square
    assert ink[32, 32] > 0.9
    assert ink[2, 2] == 0.0
    # the DoG overshoot brightens the paper side of the edge: no ink just outside the square
    assert ink[32, 13] == 0.0


def test_hard_is_binary(square):
    ink = filters.xdog(square, threshold="hard")
    assert set(np.unique(ink)) <= {0.0, 1.0}


def test_soft_close_to_hard_for_large_phi(square):
    soft = filters.xdog(square, phi=1e4)
    hard = filters.xdog(square, threshold="hard")
    assert np.mean(np.abs(soft - hard)) < 0.01


def test_dog_formula(square):
    import cv2

    s = filters.dog(square, sigma=1.0, k=2.0, p=3.0)
    g1 = cv2.GaussianBlur(square, (7, 7), 1.0, borderType=cv2.BORDER_REFLECT_101)
    g2 = cv2.GaussianBlur(square, (13, 13), 2.0, borderType=cv2.BORDER_REFLECT_101)
    np.testing.assert_allclose(s, 4 * g1 - 3 * g2, atol=1e-5)


@pytest.mark.parametrize("kw", [dict(sigma=0), dict(sigma=-1), dict(k=1.0), dict(p=-1),
                                dict(phi=0), dict(threshold="medium"), dict(epsilon=float("nan")),
                                dict(sigma="1")])
def test_bad_params(square, kw):
    with pytest.raises(ValueError):
        filters.xdog(square, **kw)


def test_keyword_only(square):
    with pytest.raises(TypeError):
        filters.xdog(square, 1.0)
