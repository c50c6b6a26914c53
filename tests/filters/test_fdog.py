import numpy as np
import pytest

import filters


def test_etf_is_tangent_to_edges():
    img = np.ones((40, 40), np.float32)
    img[:, 20:] = 0.0  # vertical edge
    t, g = filters.edge_tangent_flow(img, iterations=2)
    assert t.shape == (40, 40, 2) and g.shape == (40, 40)
    # on the edge the tangent is vertical: |ty| ~ 1
    assert np.all(np.abs(t[5:35, 19:21, 1]) > 0.99)
    norms = np.linalg.norm(t, axis=-1)
    assert np.all((np.abs(norms - 1) < 1e-4) | (norms == 0))
    assert g.max() == pytest.approx(1.0)


def test_etf_smooths_noisy_directions(rng):
    # a diagonal ramp with noise: iterations make the tangent field more coherent
    y, x = np.mgrid[0:64, 0:64].astype(np.float32)
    img = np.clip((x + y) / 128 + 0.05 * rng.standard_normal((64, 64)), 0, 1).astype(np.float32)
    t0, _ = filters.edge_tangent_flow(img, iterations=0)
    t3, _ = filters.edge_tangent_flow(img, iterations=3)
    ref = np.array([1, -1]) / np.sqrt(2)  # tangent of the isolines x + y = c
    c0 = np.abs(t0 @ ref).mean()
    c3 = np.abs(t3 @ ref).mean()
    assert c3 > c0 + 0.1
    assert c3 > 0.95


def test_fdog_square_outline(square):
    ink = filters.fdog(square, threshold="hard")
    assert ink[16, 32] == 1.0 or ink[17, 32] == 1.0  # the top side is drawn
    assert ink[32, 32] == 0.0  # the flat interior is not
    assert ink[2, 2] == 0.0


def test_fdog_lines_are_thin(square):
    ink = filters.fdog(square, threshold="hard", sigma_c=1.0)
    col = ink[:, 32]
    assert 1 <= col[8:24].sum() <= 5


def test_fdog_suppresses_isolated_noise(rng):
    img = np.full((64, 64), 0.8, np.float32)
    noisy = np.clip(img + 0.03 * rng.standard_normal(img.shape), 0, 1).astype(np.float32)
    assert filters.fdog(noisy, threshold="hard").mean() < 0.01


def test_fdog_none_returns_response(square):
    h = filters.fdog(square, threshold="none")
    assert h.min() < 0 < h.max()


def test_fdog_precomputed_flow(square):
    flow = filters.edge_tangent_flow(square)
    a = filters.fdog(square, flow=flow, etf_iterations=3)
    b = filters.fdog(square, etf_iterations=3)
    np.testing.assert_allclose(a, b, atol=1e-6)
    with pytest.raises(ValueError):
        filters.fdog(square, flow=(np.zeros((3, 3, 2)), None))


@pytest.mark.parametrize("kw", [dict(sigma_c=0), dict(rho=1.5), dict(tau=-0.1), dict(iterations=0),
                                dict(etf_radius=0), dict(threshold="x"), dict(phi=-1)])
def test_bad_params(square, kw):
    with pytest.raises(ValueError):
        filters.fdog(square, **kw)


def test_iterations_close_gaps():
    img = np.ones((48, 64), np.float32)
    img[24:, :] = 0.55  # a weak horizontal edge
    one = filters.fdog(img, threshold="hard", iterations=1, tau=0.9)
    two = filters.fdog(img, threshold="hard", iterations=2, tau=0.9)
    assert two.sum() >= one.sum()
