"""The ink style's fast flow (2026-12-20): the structure-tensor tangents and the along-flow
cascade of :func:`filters.fdog`, against the paper's ETF and traced curves."""

import numpy as np
import pytest

import filters
import sketchify
from filters._fdog import _along_flow, _along_flow_atrous, _gauss1d


def test_tensor_tangents_follow_edges_and_are_unit():
    img = np.ones((40, 40), np.float32)
    img[:, 20:] = 0.0  # vertical edge
    t, g = filters.structure_tensor_flow(img)
    assert t.shape == (40, 40, 2) and t.dtype == np.float32 and g.shape == (40, 40)
    assert np.all(np.abs(t[5:35, 18:22, 1]) > 0.99)  # along the edge
    norms = np.linalg.norm(t, axis=-1)
    assert np.all((np.abs(norms - 1) < 1e-4) | (norms == 0))
    assert g.max() == pytest.approx(1.0) and g.min() >= 0.0
    flat_t, flat_g = filters.structure_tensor_flow(np.full((16, 16), 0.5, np.float32))
    assert not flat_t.any() and not flat_g.any()  # a flat image has no direction


def test_tensor_flow_is_coherent_on_a_noisy_ramp(rng):
    y, x = np.mgrid[0:64, 0:64].astype(np.float32)
    img = np.clip((x + y) / 128 + 0.05 * rng.standard_normal((64, 64)), 0, 1).astype(np.float32)
    ref = np.array([1, -1]) / np.sqrt(2)  # tangent of the isolines x + y = c
    loose = np.abs(filters.structure_tensor_flow(img, tensor_sigma=0.3)[0] @ ref).mean()
    smooth = np.abs(filters.structure_tensor_flow(img, tensor_sigma=3.0)[0] @ ref).mean()
    assert smooth > 0.95 and smooth > loose + 0.05


@pytest.mark.parametrize("kw", [dict(tensor_sigma=0), dict(tensor_sigma=-1), dict(sigma=-1),
                                dict(tensor_sigma=float("nan"))])
def test_tensor_flow_bad_params(kw):
    with pytest.raises(ValueError):
        filters.structure_tensor_flow(np.zeros((8, 8), np.float32), **kw)


def test_atrous_impulse_has_the_asked_variance_along_the_flow():
    # horizontal tangents: the cascade must smooth along x only, with variance sigma_m^2
    # (sigma_m^2 = 2.5 = 1/2 + 4/2: steps 1 and 2, whole pixels, so bilinear adds nothing)
    h, w = 9, 41
    resp = np.zeros((h, w), np.float32)
    resp[4, 20] = 1.0
    grid = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    tx, ty = np.ones((h, w), np.float32), np.zeros((h, w), np.float32)
    out = _along_flow_atrous(resp, np.sqrt(2.5), grid, tx, ty)
    assert out.sum() == pytest.approx(1.0, abs=1e-6)
    assert np.abs(out[[0, 1, 2, 3, 5, 6, 7, 8]]).max() == 0.0  # nothing across the flow
    x = np.arange(w) - 20
    assert float((out[4] * x).sum()) == pytest.approx(0.0, abs=1e-6)
    assert float((out[4] * x * x).sum()) == pytest.approx(2.5, abs=1e-5)
    # and the cascade of sigma_m = 0 is the identity
    np.testing.assert_array_equal(_along_flow_atrous(resp, 0.0, grid, tx, ty), resp)


def test_atrous_matches_the_traced_curve_on_a_straight_edge():
    img = np.ones((48, 64), np.float32)
    img[24:, :] = 0.2
    trace = filters.fdog(img, threshold="none", along="trace")
    atrous = filters.fdog(img, threshold="none", along="atrous")
    # a straight edge: both smooth a response that is constant along it
    np.testing.assert_allclose(atrous[:, 12:52], trace[:, 12:52], atol=1e-4)
    # a noise field along a horizontal flow: the cascade smooths it like the Gaussian
    rng = np.random.default_rng(1)
    noise = rng.standard_normal((32, 64)).astype(np.float32)
    grid = np.meshgrid(np.arange(64, dtype=np.float32), np.arange(32, dtype=np.float32))
    tx, ty = np.ones((32, 64), np.float32), np.zeros((32, 64), np.float32)
    gm = _gauss1d(3.0, 9)
    a = _along_flow_atrous(noise, 3.0, grid, tx, ty)[:, 16:48]
    b = _along_flow(noise, gm / gm.sum(), grid, tx, ty)[:, 16:48]
    assert 0.7 < a.std() / b.std() < 1.3
    assert np.corrcoef(a.ravel(), b.ravel())[0, 1] > 0.9


def test_fdog_tensor_draws_the_square_and_checks_its_options(square):
    ink = filters.fdog(square, threshold="hard", flow_field="tensor", along="atrous")
    assert ink[16, 32] == 1.0 or ink[17, 32] == 1.0
    assert ink[32, 32] == 0.0 and ink[2, 2] == 0.0
    for kw in (dict(flow_field="sobel"), dict(along="straight"), dict(tensor_sigma=0)):
        with pytest.raises(ValueError):
            filters.fdog(square, **kw)


def test_ink_style_uses_the_fast_flow_and_keeps_the_paper_filter():
    style = sketchify.get_style("ink")
    assert style.params["flow_field"] == "tensor" and style.params["along"] == "atrous"
    img = np.ones((48, 48, 3), np.float32)
    img[12:36, 12:36] = 0.1
    fast = sketchify.sketch(img, style="ink").ink
    paper = sketchify.sketch(img, style="ink", flow_field="etf", along="trace").ink
    np.testing.assert_array_equal(paper, filters.fdog(img, **{**style.params, "flow_field": "etf",
                                                              "along": "trace"}))
    assert fast.shape == paper.shape and not np.array_equal(fast, paper)
    with pytest.raises(ValueError, match="flow_field"):
        sketchify.sketch(img, style="ink", flow_field="nope")
