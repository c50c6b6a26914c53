"""The edge tangent flow's compiled passes (filters._etf_jit) against its vectorised ones."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from filters import _fdog, edge_tangent_flow  # noqa: E402


def _photo(h=96, w=120):
    from skimage import data
    import cv2

    return cv2.resize(data.astronaut(), (w, h), interpolation=cv2.INTER_AREA).astype(np.float32) / 255


@pytest.mark.parametrize("radius,iterations,eta", [(5, 2, 1.0), (3, 3, 4.0), (1, 1, 0.5)])
def test_the_compiled_passes_give_the_vectorised_flow(monkeypatch, radius, iterations, eta):
    img = _photo()
    monkeypatch.setattr(_fdog, "_etf_kernels", lambda pixels: None)
    t0, m0 = edge_tangent_flow(img, radius=radius, iterations=iterations, eta=eta)
    monkeypatch.undo()
    from filters import _etf_jit

    monkeypatch.setattr(_fdog, "_etf_kernels", lambda pixels: _etf_jit)
    t1, m1 = edge_tangent_flow(img, radius=radius, iterations=iterations, eta=eta)
    assert np.array_equal(m0, m1)
    # the same sums in the same order; 1e-5 leaves room for an exp() that rounds differently
    np.testing.assert_allclose(t1, t0, atol=1e-5)
    assert np.abs(np.linalg.norm(t1, axis=-1)[np.linalg.norm(t0, axis=-1) > 0] - 1).max() < 1e-5


def test_a_radius_wider_than_the_image_and_a_one_pixel_image():
    from filters import _etf_jit

    img = _photo(3, 40)
    for axis_fn in (_etf_jit.etf_rows, _etf_jit.etf_cols):
        tx = np.ones((3, 40), np.float32)
        ty = np.zeros((3, 40), np.float32)
        ax, ay = axis_fn(tx, ty, np.zeros((3, 40), np.float32), 2, np.float32(2.0))
        assert np.allclose(ax, 2.5) and np.allclose(ay, 0)  # 5 equal neighbours, weight 1/2 each
    t, _ = edge_tangent_flow(img, radius=9)
    assert t.shape == (3, 40, 2) and np.isfinite(t).all()


def test_small_photos_skip_numba_until_it_is_loaded(monkeypatch):
    import sys

    monkeypatch.delitem(sys.modules, "numba", raising=False)
    assert _fdog._etf_kernels(_fdog.JIT_PIXELS - 1) is None
    assert _fdog._etf_kernels(_fdog.JIT_PIXELS) is not None
    import numba  # noqa: F401 - loaded by someone: every size uses the kernels

    assert _fdog._etf_kernels(10) is not None
