"""The closed-form colours of given stroke shapes (:func:`painting.solve_colours`)."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from painting import colour_weights, params_to_strokes, solve_colours  # noqa: E402
from vectorize import rasterize  # noqa: E402


def _params(n=40, seed=0):
    g = torch.Generator().manual_seed(seed)
    p = torch.rand(n, 13, generator=g, dtype=torch.float64)
    p[:, 6:8] = p[:, 6:8] * 0.08 + 0.02  # radii 2-10 % of the canvas: strokes overlap, most show
    p[:, 8:10] = p[:, 8:10] * 0.6 + 0.3
    return p


def _canvas(p, w, h):
    ctrl, rad, op, col = params_to_strokes(p, w, h)
    return rasterize(ctrl, rad, op, h, w, color=col, mode="paint")


def test_weights_reproduce_the_painted_canvas():
    p, w, h = _params(), 37, 29
    W, w0 = colour_weights(p, w, h)
    mine = W @ p[:, 10:13].numpy() + w0[:, None]  # white background
    ref = _canvas(p, w, h)[0].reshape(3, -1).t().numpy()
    assert W.shape == (w * h, 40) and np.abs(mine - ref).max() < 1e-6


def test_solve_recovers_the_colours_that_painted_the_target():
    p, w, h = _params(), 37, 29
    target = _canvas(p, w, h)
    W, _ = colour_weights(p, w, h)
    seen = np.asarray(W.sum(0)).ravel() > 1.0  # strokes that show on at least a pixel's worth
    wrong = p.clone()
    wrong[:, 10:13] = torch.rand(40, 3, generator=torch.Generator().manual_seed(5), dtype=torch.float64)
    back = solve_colours(wrong, target, lam=1e-6)
    assert seen.sum() > 30
    assert torch.allclose(back[seen, 10:13], p[seen, 10:13], atol=1e-3)
    assert torch.equal(back[:, :10], wrong[:, :10])  # the shapes are untouched
    assert float((_canvas(back, w, h) - target).abs().max()) < 1e-3


def test_solve_lowers_the_squared_error_to_a_photo_and_keeps_hidden_strokes():
    p, w, h = _params(seed=1), 32, 32
    p[0, 8:10] = 0.0  # a transparent stroke: nothing of it shows
    yy, xx = torch.meshgrid(torch.linspace(0, 1, h, dtype=torch.float64), torch.linspace(0, 1, w, dtype=torch.float64),
                            indexing="ij")
    photo = torch.stack([xx, yy, 0.5 * (xx + yy)])[None]
    back = solve_colours(p, photo)
    before = float(((_canvas(p, w, h) - photo) ** 2).mean())
    after = float(((_canvas(back, w, h) - photo) ** 2).mean())
    assert after < 0.5 * before
    assert torch.allclose(back[0, 10:13], p[0, 10:13], atol=1e-9)  # the ridge keeps its colour
    assert float(back[:, 10:13].min()) >= 0 and float(back[:, 10:13].max()) <= 1


def test_solve_rejects_bad_shapes_and_ridge():
    p = _params()
    with pytest.raises(ValueError, match="params"):
        solve_colours(p[:, :12], torch.rand(3, 8, 8))
    with pytest.raises(ValueError, match="target"):
        solve_colours(p, torch.rand(8, 8))
    with pytest.raises(ValueError, match="lam"):
        solve_colours(p, torch.rand(3, 8, 8), lam=0)


def test_numba_and_torch_paths_solve_alike():
    pytest.importorskip("numba")
    p, w, h = _params(seed=2), 30, 26
    g = torch.Generator().manual_seed(3)
    photo = torch.rand(1, 3, h, w, generator=g, dtype=torch.float64)
    a = solve_colours(p, photo, backend="numba")
    b = solve_colours(p, photo, backend="torch")
    assert not torch.allclose(a, p)
    assert torch.allclose(a, b, atol=1e-6)
    with pytest.raises(ValueError, match="backend"):
        solve_colours(p, photo, backend="cuda")
