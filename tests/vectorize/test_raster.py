import numpy as np
import pytest

torch = pytest.importorskip("torch")

from vectorize import Rasterizer, bezier_points, closest_t, rasterize, rasterize_dense  # noqa: E402


def _strokes(n, size, g, dtype=torch.float32):
    c = torch.rand(n, 3, 2, generator=g, dtype=dtype) * size
    c[:, 1:] = c[:, :1] + (c[:, 1:] - c[:, :1]) * 0.3
    r = torch.rand(n, 2, generator=g, dtype=dtype) * 2 + 0.5
    o = torch.rand(n, 2, generator=g, dtype=dtype) * 0.8 + 0.2
    col = torch.rand(n, 3, generator=g, dtype=dtype)
    return c, r, o, col


def test_closest_t_matches_dense_sampling():
    g = torch.Generator().manual_seed(0)
    ctrl = torch.rand(200, 3, 2, generator=g, dtype=torch.float64) * 20
    ctrl[:10, 1] = (ctrl[:10, 0] + ctrl[:10, 2]) / 2  # straight, uniformly parametrised
    pts = torch.rand(200, 2, generator=g, dtype=torch.float64) * 20
    t = closest_t(ctrl, pts)
    d = (bezier_points(ctrl, t) - pts).norm(dim=-1)
    ts = torch.linspace(0, 1, 20001, dtype=torch.float64)
    dense = (bezier_points(ctrl[:, None], ts[None].expand(200, -1)) - pts[:, None]).norm(dim=-1).min(1).values
    assert torch.all(d <= dense + 1e-6)
    assert (d - dense).abs().max() < 1e-5


@pytest.mark.parametrize("mode", ["ink", "paint"])
def test_culled_equals_dense(mode, device):
    g = torch.Generator().manual_seed(1)
    c, r, o, col = [x.to(device) for x in _strokes(40, 48, g)]
    a = rasterize(c, r, o, 40, 48, color=col, mode=mode, softness=0.5)
    b = rasterize_dense(c, r, o, 40, 48, color=col, mode=mode, softness=0.5)
    assert a.shape == b.shape
    assert (a - b).abs().max() < 3e-3  # only the culled sigmoid tail (reach 8 softness) differs


def test_ink_known_values():
    c = torch.tensor([[[4.0, 16.0], [16.0, 16.0], [28.0, 16.0]]])
    ink = rasterize(c, torch.full((1, 2), 2.0), torch.ones(1, 2), 32, 32, softness=0.25)[0, 0]
    assert ink[15, 16] > 0.99 and ink[16, 16] > 0.99  # centre rows of the line
    assert ink[12, 16] < 0.01  # 3.5 px from the line centre, radius 2
    assert ink[16, 0] < 0.01  # beyond the round cap


def test_width_varies_along_stroke():
    c = torch.tensor([[[4.0, 32.0], [32.0, 32.0], [60.0, 32.0]]])
    ink = rasterize(c, torch.tensor([[1.0, 5.0]]), torch.ones(1, 2), 64, 64, softness=0.3)[0, 0]
    assert ink[:, 8].sum() < ink[:, 56].sum()


def test_paint_order_and_intermediates():
    c = torch.tensor([[[4.0, 8.0], [8.0, 8.0], [12.0, 8.0]]] * 2)
    r = torch.full((2, 2), 4.0)
    o = torch.ones(2, 2)
    col = torch.tensor([[1.0, 0, 0], [0, 0, 1.0]])
    out = rasterize(c, r, o, 16, 16, color=col, mode="paint", softness=0.1)
    assert out[0, 2, 8, 8] > 0.99 and out[0, 0, 8, 8] < 0.01  # the later (blue) stroke is on top
    final, frames = rasterize_dense(c, r, o, 16, 16, color=col, mode="paint", softness=0.1, return_all=True)
    assert frames.shape == (2, 3, 16, 16)
    assert frames[0][0, 8, 8] > 0.99  # after the first stroke the canvas is red there
    assert torch.allclose(frames[-1], final[0])


def test_gradcheck_ink_and_paint():
    g = torch.Generator().manual_seed(2)
    c, r, o, col = _strokes(3, 10, g, torch.float64)
    c.requires_grad_(True)
    r.requires_grad_(True)
    col.requires_grad_(True)
    f = lambda c_, r_: rasterize(c_, r_, o, 10, 10, softness=0.7, mode="ink")  # noqa: E731
    assert torch.autograd.gradcheck(f, (c, r), eps=1e-6, atol=1e-4)
    fp = lambda c_, col_: rasterize(c_, r, o, 10, 10, color=col_, softness=0.7, mode="paint")  # noqa: E731
    assert torch.autograd.gradcheck(fp, (c, col), eps=1e-6, atol=1e-4)


def test_module_equals_function():
    g = torch.Generator().manual_seed(3)
    c, r, o, col = _strokes(5, 20, g)
    m = Rasterizer(20, 24, softness=0.4)
    assert torch.equal(m(c, r, o), rasterize(c, r, o, 20, 24, softness=0.4))
    assert "20x24" in repr(m)


def test_empty_and_offscreen():
    e = torch.zeros(0, 3, 2)
    z = torch.zeros(0, 2)
    assert rasterize(e, z, z, 8, 8).sum() == 0
    assert torch.all(rasterize(e, z, z, 8, 8, mode="paint", color=torch.zeros(0, 3)) == 1)
    far = torch.tensor([[[500.0, 500.0], [510.0, 500.0], [520.0, 500.0]]])
    assert rasterize(far, torch.ones(1, 2), torch.ones(1, 2), 8, 8).sum() == 0


def test_bad_arguments():
    c = torch.zeros(1, 3, 2)
    with pytest.raises(ValueError, match="control"):
        rasterize(torch.zeros(1, 2, 2), torch.ones(1, 2), torch.ones(1, 2), 8, 8)
    with pytest.raises(ValueError, match="radius"):
        rasterize(c, torch.ones(2, 2), torch.ones(1, 2), 8, 8)
    with pytest.raises(ValueError, match="mode"):
        rasterize(c, torch.ones(1, 2), torch.ones(1, 2), 8, 8, mode="oil")
    with pytest.raises(ValueError, match="softness"):
        rasterize(c, torch.ones(1, 2), torch.ones(1, 2), 8, 8, softness=0)
    with pytest.raises(ValueError, match="height"):
        rasterize(c, torch.ones(1, 2), torch.ones(1, 2), 0, 8)


def test_paint_mode_float32_keeps_its_precision_on_a_big_canvas():
    """The paint compositing runs prefix sums over every (stroke, pixel) pair of the canvas; in
    float32 they grew to millions and lost whole units (0.19 of a pixel at 512 px, 300
    strokes). Many large opaque overlapping strokes: float32 must match float64."""
    g = torch.Generator().manual_seed(0)
    n, size = 60, 160
    ctrl = torch.rand(n, 3, 2, generator=g, dtype=torch.float64) * size
    rad = 20 + 20 * torch.rand(n, 2, generator=g, dtype=torch.float64)
    opa = torch.ones(n, 2, dtype=torch.float64)
    col = torch.rand(n, 3, generator=g, dtype=torch.float64)
    a64 = rasterize(ctrl, rad, opa, size, size, color=col, mode="paint")
    a32 = rasterize(ctrl.float(), rad.float(), opa.float(), size, size, color=col.float(), mode="paint")
    assert a32.dtype == torch.float32
    assert float((a32.double() - a64).abs().max()) < 1e-3
