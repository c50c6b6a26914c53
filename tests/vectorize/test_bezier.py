import numpy as np
import pytest

from vectorize import bezier


def _curves(rng, n=40):
    return rng.normal(size=(n, 3, 2)) * rng.uniform(1, 30, size=(n, 1, 1))


def test_evaluate_end_points_and_middle(rng):
    c = _curves(rng)
    np.testing.assert_allclose(bezier.evaluate(c, np.zeros(len(c))), c[:, 0])
    np.testing.assert_allclose(bezier.evaluate(c, np.ones(len(c))), c[:, 2])
    np.testing.assert_allclose(bezier.evaluate(c, np.full(len(c), 0.5)), (c[:, 0] + 2 * c[:, 1] + c[:, 2]) / 4)


def test_derivative_bases_agree_and_match_finite_differences(rng):
    c = _curves(rng)
    t = rng.uniform(0.1, 0.9, len(c))
    d = bezier.derivative(c, t)
    np.testing.assert_allclose(bezier.derivative(c, t, basis="bernstein"), d, rtol=1e-9, atol=1e-9)
    h = 1e-6
    fd = (bezier.evaluate(c, t + h) - bezier.evaluate(c, t - h)) / (2 * h)
    np.testing.assert_allclose(d, fd, rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="basis"):
        bezier.derivative(c, t, basis="chebyshev")


def test_closest_t_numpy_matches_dense_sampling(rng):
    c = _curves(rng, 200)
    pts = c.mean(1) + rng.normal(size=(200, 2)) * 5
    dense = np.linspace(0, 1, 4001)
    d_dense = np.linalg.norm(bezier.evaluate(c[:, None], dense[None]) - pts[:, None], axis=-1).min(1)
    for basis in ("power", "bernstein"):
        t = bezier.closest_t_np(c, pts, steps=6, basis=basis)
        d = np.linalg.norm(bezier.evaluate(c, t) - pts, axis=-1)
        assert np.mean(d <= d_dense + 1e-3) > 0.97  # Newton from 11 samples: nearly always the best
    one = bezier.closest_t_np(c[0], pts[:5])  # one curve for all points
    np.testing.assert_array_equal(one, bezier.closest_t_np(np.repeat(c[:1], 5, 0), pts[:5]))


def test_closest_t_torch_is_exact_and_agrees_with_numpy(rng):
    torch = pytest.importorskip("torch")
    c = _curves(rng, 100)
    pts = c.mean(1) + rng.normal(size=(100, 2)) * 3
    t = bezier.closest_t_torch(torch.as_tensor(c), torch.as_tensor(pts)).numpy()
    d = np.linalg.norm(bezier.evaluate(c, t) - pts, axis=-1)
    tn = bezier.closest_t_np(c, pts, steps=8)
    dn = np.linalg.norm(bezier.evaluate(c, tn) - pts, axis=-1)
    assert np.all(d <= dn + 1e-6)


def test_length_curvature_known_values_and_backends_agree(rng):
    torch = pytest.importorskip("torch")
    line = np.array([[[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]]])
    ln, cv = bezier.length_curvature_np(line)
    assert ln[0] == pytest.approx(10.0) and cv[0] == pytest.approx(0.0, abs=1e-12)
    assert bezier.control_polygon_length(line)[0] == pytest.approx(10.0)
    c = _curves(rng)
    ln, cv = bezier.length_curvature_np(c)
    lt, ct = bezier.length_curvature_torch(torch.as_tensor(c))
    np.testing.assert_allclose(lt.numpy(), ln, rtol=1e-6)
    np.testing.assert_allclose(ct.numpy(), cv, rtol=1e-3, atol=1e-6)
    assert np.all(bezier.control_polygon_length(c) >= ln - 1e-6)  # the polygon bounds the curve
    np.testing.assert_allclose(bezier.control_polygon_length(torch.as_tensor(c)).numpy(),
                               bezier.control_polygon_length(c))


def test_length_curvature_gradient_matches_finite_differences(rng):
    c = _curves(rng, 10)
    p0, p1, p2 = c[:, 0], c[:, 1], c[:, 2]
    ln, cv, dln, dcv = bezier.length_curvature_grad_np(p0, p1, p2)
    h = 1e-5
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        lp, cp, _, _ = bezier.length_curvature_grad_np(p0, p1 + e, p2)
        lm, cm, _, _ = bezier.length_curvature_grad_np(p0, p1 - e, p2)
        np.testing.assert_allclose(dln[:, k], (lp - lm) / (2 * h), rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(dcv[:, k], (cp - cm) / (2 * h), rtol=1e-3, atol=1e-6)
