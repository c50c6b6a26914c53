"""Painting: the guidance loss against the dense reference, direct optimisation, SVG, animation."""

import io

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from painting import (PaintParams, grid_init, paint_guidance, paint_optimize, painting_svg,  # noqa: E402
                      render_painting)
from vectorize import StrokeSet, rasterize, rasterize_dense  # noqa: E402


def _strokes(n=30, h=33, w=29, seed=0):
    g = torch.Generator().manual_seed(seed)
    ctrl = torch.rand(n, 3, 2, generator=g, dtype=torch.float64) * torch.tensor([w, h], dtype=torch.float64)
    rad = torch.rand(n, 2, generator=g, dtype=torch.float64) * 3 + 0.5
    op = torch.rand(n, 2, generator=g, dtype=torch.float64) * 0.8 + 0.2
    col = torch.rand(n, 3, generator=g, dtype=torch.float64)
    tgt = torch.rand(1, 3, h, w, generator=g, dtype=torch.float64)
    return ctrl, rad, op, col, tgt


@pytest.mark.parametrize("every", [1, 6, 30])
def test_guidance_equals_mean_over_dense_frames(every):
    ctrl, rad, op, col, tgt = _strokes()
    canvas, g = paint_guidance(ctrl, rad, op, col, tgt, every=every, reach=80)
    ref, frames = rasterize_dense(ctrl, rad, op, 33, 29, color=col, mode="paint", return_all=True)
    ck = list(range(every, 31, every)) or [30]
    ck = ck if ck[-1] == 30 else ck + [30]
    want = torch.stack([(frames[t - 1] - tgt[0]).abs().mean() for t in ck]).mean()
    assert torch.allclose(canvas, ref, atol=1e-10)
    assert float(g) == pytest.approx(float(want), rel=1e-9)


def test_guidance_gradients_flow_and_match_culled_canvas():
    ctrl, rad, op, col, tgt = _strokes(12)
    for t in (ctrl, rad, op, col):
        t.requires_grad_(True)
    canvas, g = paint_guidance(ctrl, rad, op, col, tgt, every=1)
    g.backward()
    assert all(t.grad is not None and torch.isfinite(t.grad).all() for t in (ctrl, rad, op, col))
    plain = rasterize(ctrl, rad, op, 33, 29, color=col, mode="paint")
    assert torch.allclose(canvas, plain, atol=1e-9)


@pytest.mark.parametrize("every", [1, 6, 30])
def test_numba_kernel_matches_torch_values_and_gradients(every):
    pytest.importorskip("numba")
    xs = _strokes()
    xs[0][3] = torch.tensor([[2.0, 2.0], [10.0, 10.0], [18.0, 18.0]], dtype=torch.float64)  # straight
    xs[0][4] = xs[0][4, :1].expand(3, 2).clone()  # a single point
    xs[0][5, :, 0] -= 40  # off the canvas
    res = {}
    for backend in ("torch", "numba"):
        ins = [x.clone().requires_grad_(True) for x in xs[:4]]
        canvas, g = paint_guidance(*ins, xs[4], every=every, backend=backend)
        # a second loss on the final canvas exercises the canvas-gradient path of the kernel
        (g + 0.01 * (canvas * xs[4]).sum()).backward()
        res[backend] = (canvas.detach(), g.detach(), [i.grad for i in ins])
    (ca, ga, da), (cb, gb, db) = res["torch"], res["numba"]
    assert torch.allclose(ca, cb, atol=1e-12)
    assert float(ga) == pytest.approx(float(gb), rel=1e-12)
    for a, b in zip(da, db):
        assert torch.allclose(a, b, rtol=1e-9, atol=1e-12)


def test_numba_kernel_loss_only_gradient_and_float32():
    pytest.importorskip("numba")
    xs = [x.float() for x in _strokes(40, 24, 40, seed=3)]
    res = {}
    for backend in ("torch", "numba"):
        ins = [x.clone().requires_grad_(True) for x in xs[:4]]
        canvas, g = paint_guidance(*ins, xs[4], every=5, backend=backend)
        (3.0 * g).backward()  # canvas unused: the kernel's stored gradient, scaled
        res[backend] = (canvas.detach(), [i.grad for i in ins])
        assert canvas.dtype == torch.float32 and canvas.shape == (1, 3, 24, 40)
    assert torch.allclose(res["torch"][0], res["numba"][0], atol=1e-5)
    for a, b in zip(res["torch"][1], res["numba"][1]):
        assert torch.allclose(a, b, rtol=1e-3, atol=1e-5)


def test_numba_kernel_leaves_torch_thread_count_alone():
    """numba's OpenMP layer shares the OpenMP runtime with torch: running the kernel must not
    change the thread count torch was given (it did: 1 became one per core, and every later
    small torch op ran oversubscribed beside other jobs)."""
    pytest.importorskip("numba")
    keep = torch.get_num_threads()
    try:
        torch.set_num_threads(1)
        ins = [x.clone().requires_grad_(True) for x in _strokes()[:4]]
        canvas, g = paint_guidance(*ins, _strokes()[4], every=2, backend="numba")
        assert torch.get_num_threads() == 1
        (g + 0.01 * canvas.sum()).backward()  # the backward pass runs the kernel again
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(keep)


def test_guidance_bad_backend():
    xs = _strokes(3)
    with pytest.raises(ValueError, match="backend"):
        paint_guidance(*xs, backend="cuda-magic")


@pytest.mark.parametrize("backend", ["torch", "numba"])
def test_guidance_every_beyond_stroke_count(backend):
    if backend == "numba":
        pytest.importorskip("numba")
    ctrl, rad, op, col, tgt = _strokes(10)
    _, g_last = paint_guidance(ctrl, rad, op, col, tgt, every=10, backend=backend)
    _, g = paint_guidance(ctrl, rad, op, col, tgt, every=100, backend=backend)  # only the last canvas
    assert float(g) == pytest.approx(float(g_last))
    e = torch.zeros(0, 3, 2, dtype=torch.float64)
    canvas, g0 = paint_guidance(e, e[:, 0], e[:, 0], e[:, :, 0], tgt, every=2, backend=backend)
    assert float(g0) == pytest.approx(float((1 - tgt).abs().mean()))


def test_numba_kernel_refuses_what_it_cannot_differentiate():
    pytest.importorskip("numba")
    ctrl, rad, op, col, tgt = _strokes(8)
    col.requires_grad_(True)
    _, g = paint_guidance(ctrl, rad, op, col, tgt, backend="numba")
    with pytest.raises(RuntimeError, match="differentiable once"):  # no silent zero 2nd-order terms
        torch.autograd.grad(g, col, create_graph=True)
    t = tgt.clone().requires_grad_(True)
    with pytest.raises(ValueError, match="target or background"):
        paint_guidance(ctrl, rad, op, col, t, backend="numba")
    _, g = paint_guidance(ctrl, rad, op, col, t)  # auto: falls back to torch and differentiates it
    g.backward()
    assert t.grad is not None and float(t.grad.abs().sum()) > 0


def test_numba_kernel_huge_radius_bins_like_torch():
    pytest.importorskip("numba")
    ctrl, rad, op, col, tgt = _strokes(6)
    rad[0] = 1e20
    a, ga = paint_guidance(ctrl, rad, op, col, tgt, backend="torch")
    b, gb = paint_guidance(ctrl, rad, op, col, tgt, backend="numba")
    assert torch.allclose(a, b, atol=1e-9) and float(ga) == pytest.approx(float(gb))


def test_relocation_on_a_tiny_canvas_with_many_strokes():
    img = np.random.default_rng(0).random((16, 64, 3)).astype(np.float32)  # a 16 x 8 canvas
    strokes, info = paint_optimize(img, PaintParams(strokes=400, size=16, steps=4, relocate_every=1))
    assert len(strokes) == 400 and info["relocated"] > 0


def test_grid_init_layout():
    tgt = torch.rand(1, 3, 20, 30)
    p = grid_init(tgt, 10, generator=torch.Generator().manual_seed(0))
    assert p.shape == (10, 13) and float(p.min()) >= 0 and float(p.max()) <= 1


@pytest.fixture
def photo_small(photo):
    return photo[:48, :64]


def test_direct_optimisation_lowers_l1_and_keeps_aspect(photo_small):
    strokes, info = paint_optimize(photo_small, PaintParams(strokes=36, size=48, steps=40, lr=0.08))
    assert (info["width"], info["height"]) == (48, 36)  # 64 x 48 photo, longer side 48
    assert info["loss"][-1] < 0.7 * info["loss"][0]
    big = render_painting(strokes, 200)
    assert big.shape == (150, 200, 3)


def test_coarse_to_fine_runs_half_size_first_and_ends_at_full_size(photo_small):
    """coarse_fraction: the first steps see the photo at half the size; the strokes (fractions
    of the canvas) carry over, and the result is at full size and still fits the photo."""
    sizes = []
    strokes, info = paint_optimize(photo_small, PaintParams(strokes=36, size=48, steps=40, lr=0.08,
                                                            coarse_fraction=0.5),
                                   callback=lambda step, canvas: sizes.append(tuple(canvas.shape[-2:])))
    assert sizes[:20] == [(18, 24)] * 20 and sizes[20:] == [(36, 48)] * 20
    assert (info["width"], info["height"]) == (48, 36)
    assert info["loss"][-1] < 0.7 * info["loss"][0]


@pytest.mark.parametrize("brush", ["coarse", "short-thin", "noisy"])
def test_brushes_run(photo_small, brush):
    strokes, info = paint_optimize(photo_small, PaintParams(strokes=16, size=32, steps=5, brush=brush))
    assert len(strokes) == 16


def test_shape_penalties_make_short_thin_strokes(photo_small):
    base = PaintParams(strokes=16, size=32, steps=60, lr=0.1, brush="medium", init_std=0.3)
    st = PaintParams(strokes=16, size=32, steps=60, lr=0.1, brush="short-thin", init_std=0.3, lam_shape=5.0)
    _, a = paint_optimize(photo_small, base)
    _, b = paint_optimize(photo_small, st)
    arc = lambda p: (np.linalg.norm(p[:, 0:2] - p[:, 2:4], axis=1) + np.linalg.norm(p[:, 2:4] - p[:, 4:6], axis=1))  # noqa: E731
    assert arc(b["params"]).mean() < arc(a["params"]).mean()
    assert b["params"][:, 6:8].mean() < a["params"][:, 6:8].mean() + 1e-6


def test_svg_matches_raster_render(photo_small):
    cairosvg = pytest.importorskip("cairosvg")
    from PIL import Image

    strokes, _ = paint_optimize(photo_small, PaintParams(strokes=25, size=48, steps=30))
    ras = render_painting(strokes, 192)
    svg = painting_svg(strokes, 192)
    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=ras.shape[1], output_height=ras.shape[0])
    ren = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), np.float32) / 255
    assert svg.count("<path") == 25
    assert np.abs(ren - ras).mean() < 0.04
    assert painting_svg(strokes, 192) == svg  # byte-stable


def test_animation_frames(photo_small):
    strokes, _ = paint_optimize(photo_small, PaintParams(strokes=20, size=32, steps=3))
    img, frames = render_painting(strokes, 64, frames_every=6)
    assert len(frames) == 4  # after 6, 12, 18 and 20 strokes
    np.testing.assert_allclose(frames[-1], img, atol=2e-3)  # incremental vs one pass: float rounding


def test_bad_params():
    with pytest.raises(ValueError, match="brush"):
        PaintParams(brush="cubist")
    with pytest.raises(ValueError, match="strokes"):
        PaintParams(strokes=0)


def test_thirteen_parameter_mapping():
    from painting import params_to_strokes

    p = torch.tensor([[0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 0.1, 0.2, 0.3, 0.9, 1.0, 0.5, 0.0]])
    ctrl, rad, op, col = params_to_strokes(p, 200, 100)
    assert ctrl.tolist() == [[[0.0, 0.0], [100.0, 50.0], [200.0, 100.0]]]  # x by width, y by height
    assert rad[0].tolist() == pytest.approx([0.1 * 200 + 0.25, 0.2 * 200 + 0.25])  # of the longer side
    assert op[0].tolist() == pytest.approx([0.3, 0.9]) and col[0].tolist() == [1.0, 0.5, 0.0]


def test_shape_penalty_values_on_hand_made_strokes():
    from painting import shape_penalty as _shape_penalty

    p = torch.zeros(2, 13)
    p[0, :6] = torch.tensor([0.0, 0.0, 0.3, 0.4, 0.3, 0.8])  # polygon 0.5 + 0.4 = 0.9 -> 0.6 over
    p[1, :6] = torch.tensor([0.5, 0.5, 0.6, 0.5, 0.6, 0.6])  # 0.1 + 0.1 = 0.2 -> under the limit
    p[0, 6:8] = torch.tensor([0.04, 0.08])  # mean 0.06 -> 0.01 over 0.05
    p[1, 6:8] = torch.tensor([0.01, 0.01])
    assert float(_shape_penalty(p, ("length",), 0.3, 0.05)) == pytest.approx(0.6)
    assert float(_shape_penalty(p, ("radius",), 0.3, 0.05)) == pytest.approx(0.01)
    assert float(_shape_penalty(p, ("length", "radius"), 0.3, 0.05)) == pytest.approx(0.61)
    assert float(_shape_penalty(p, (), 0.3, 0.05)) == 0.0


def test_relocation_moves_hidden_strokes_to_the_error():
    from painting import relocate as _relocate
    from painting._params import logit as _logit

    tgt = torch.ones(1, 3, 32, 32)
    tgt[0, 1:, 14:30, 2:18] = 0.0  # a red patch on white, which the painting lacks
    p = torch.tensor([
        [0.1, 0.1, 0.5, 0.5, 0.9, 0.9, 0.3, 0.3, 1.0, 1.0, 1, 1, 1],  # big white stroke: visible
        [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0, 1e-3, 1e-3, 0, 1, 0],  # all but transparent
    ])
    z = _logit(p).clone().requires_grad_(True)
    opt = torch.optim.Adam([z], lr=0.1)
    z.grad = torch.ones_like(z)
    opt.step()
    before = z.detach().clone()
    gen = torch.Generator().manual_seed(0)
    moved = _relocate(z, opt, tgt, 32, 32, PaintParams(strokes=2, size=32), gen, "auto")
    q = torch.sigmoid(z.detach())
    assert moved == 1
    assert torch.allclose(z.detach()[0], before[0])  # the visible stroke keeps its place and values
    cx, cy = float(q[1, 2]) * 32, float(q[1, 3]) * 32  # the re-seeded stroke is now last
    assert 0 <= cx <= 20 and 12 <= cy <= 32  # near the red patch
    assert q[1, 10] > 0.99 and q[1, 11] < 0.01  # with the photo's colour there
    assert q[1, 8] == pytest.approx(0.9, abs=1e-3)
    assert float(opt.state[z]["exp_avg"][1].abs().sum()) == 0.0  # fresh Adam moments


def test_relocation_bad_value():
    with pytest.raises(ValueError, match="relocate_every"):
        PaintParams(relocate_every=-1)


@pytest.mark.parametrize("backend", ["torch", "numba"])
def test_guidance_with_every_stroke_off_canvas_has_zero_gradients(backend):
    if backend == "numba":
        pytest.importorskip("numba")
    ctrl, rad, op, col, tgt = _strokes(4)
    ctrl = (ctrl - 500).requires_grad_(True)
    canvas, g = paint_guidance(ctrl, rad, op, col, tgt, backend=backend)
    g.backward()
    assert torch.all(canvas == 1) and float(ctrl.grad.abs().sum()) == 0


@pytest.mark.parametrize("kw, name", [
    (dict(strokes=0), "strokes"), (dict(strokes=10001), "strokes"), (dict(strokes=2.5), "strokes"),
    (dict(strokes="300"), "strokes"), (dict(size=15), "size"), (dict(size=10**9), "size"),
    (dict(steps=-1), "steps"), (dict(steps=100_001), "steps"), (dict(steps=float("inf")), "steps"),
    (dict(relocate_every=-1), "relocate_every"), (dict(relocate_every=10**9), "relocate_every"),
    (dict(seed=-1), "seed"), (dict(seed=99999999999999999999999), "seed"), (dict(seed=1.0), "seed"),
    (dict(lr=0), "lr"), (dict(lr=float("nan")), "lr"), (dict(lr=1e3), "lr"),
    (dict(lam_guide=-1), "lam_guide"), (dict(lam_perc=float("inf")), "lam_perc"),
    (dict(lam_shape=1e9), "lam_shape"), (dict(length_limit=-0.1), "length_limit"),
    (dict(radius_limit=float("nan")), "radius_limit"), (dict(init_std=2.0), "init_std"),
    (dict(relocate_min=-1.0), "relocate_min"), (dict(brush=None), "brush"),
    (dict(coarse_fraction=1.0), "coarse_fraction"), (dict(coarse_fraction=-0.1), "coarse_fraction"),
])
def test_paint_params_bounds(kw, name):
    with pytest.raises(ValueError, match=name):
        PaintParams(**kw)


def test_paint_params_extremes_accepted():
    PaintParams(strokes=10000, size=1024, steps=100_000, relocate_every=0, seed=2**63 - 1, lr=10.0)
    PaintParams(strokes=np.int64(5), seed=np.int64(3))


def _tiny_painting():
    ctrl = torch.tensor([[[2.0, 2.0], [8.0, 6.0], [14.0, 10.0]]])
    s = StrokeSet.from_torch(ctrl, torch.tensor([[1.5, 1.0]]), torch.tensor([[0.9, 0.9]]),
                             torch.tensor([[0.2, 0.4, 0.6]]))
    s.meta.update(width=16, height=12, kind="painting")
    return s


@pytest.mark.parametrize("kw, name", [
    (dict(width=100_000_000), "width"), (dict(width=0), "width"), (dict(width=2.5), "width"),
    (dict(height=10**9), "height"), (dict(width=16384), "width"),  # 16384 x 12288 > 2**24 px
    (dict(height=16000), "height"), (dict(width=64, frames_every=-1), "frames_every"),
    (dict(width=6000), "width"),  # 6000 x 4500 > 2**24 px
    (dict(width=64, softness=0), "softness"), (dict(width=64, softness=float("nan")), "softness"),
])
def test_render_size_is_bounded_before_any_work(kw, name):
    with pytest.raises(ValueError, match=name):
        render_painting(_tiny_painting(), **kw)


def test_animation_frames_are_budgeted():
    from painting import check_render_size

    assert check_render_size(4096, 4096) == (4096, 4096)
    img, frames = render_painting(_tiny_painting(), 64, frames_every=1)
    assert len(frames) == 1 and img.shape == (48, 64, 3)
    one = _tiny_painting()
    many = StrokeSet(np.repeat(one.control, 100, 0), np.repeat(one.radius, 100, 0),
                     np.repeat(one.opacity, 100, 0), np.repeat(one.color, 100, 0), meta=dict(one.meta))
    with pytest.raises(ValueError, match="frames_every"):  # 100 frames of 1024 x 768 > 2**25 px
        render_painting(many, 1024, frames_every=1)


def test_painting_svg_bounds():
    s = _tiny_painting()
    assert painting_svg(s, 64).startswith("<svg")
    for kw, name in [(dict(width=100_000_000), "width"), (dict(width=64, height=10**9), "height"),
                     (dict(width=64, precision=99), "precision")]:
        with pytest.raises(ValueError, match=name):
            painting_svg(s, **kw)
