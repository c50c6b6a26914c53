"""Coarse-to-fine painting with a painter network (painting._levels.paint_levels): the levels'
strokes shrink, error-driven selection (a flat photo, a detailed corner), the stroke budget,
SVG against raster, determinism, argument checks; a fake predictor except for the last tests,
which use the shipped painter network."""

import io
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from painting import paint_levels, painting_svg, render_painting  # noqa: E402


def fake_predict(x, grid=10, per_cell=3):
    """A stand-in for the grid decoder: ``per_cell`` short strokes per cell of a grid x grid
    grid (stroke i in cell i % grid**2), each with its cell's mean colour of the patch."""
    n = x.shape[0]
    cy, cx = torch.meshgrid((torch.arange(grid) + 0.5) / grid, (torch.arange(grid) + 0.5) / grid, indexing="ij")
    c = torch.stack([cx.reshape(-1), cy.reshape(-1)], 1).repeat(per_cell, 1)  # (T, 2)
    t = c.shape[0]
    layer = torch.linspace(-1, 1, per_cell).repeat_interleave(grid * grid)[:, None]
    off = torch.tensor([0.4 / grid, 0.1 / grid]) * layer
    d = torch.tensor([0.4 / grid, 0.0])
    mean = torch.nn.functional.adaptive_avg_pool2d(torch.as_tensor(x), grid).flatten(2).transpose(1, 2)
    p = torch.cat([(c + off - d).expand(n, t, 2), (c + off).expand(n, t, 2), (c + off + d).expand(n, t, 2),
                   torch.full((n, t, 2), 0.6 / grid), torch.full((n, t, 2), 0.9), mean.repeat(1, per_cell, 1)], -1)
    return p.clamp(0, 1)


@pytest.fixture
def textured():
    """A 96 x 128 photo with detail everywhere (gradient, stripes, noise)."""
    rng = np.random.default_rng(1)
    y, x = np.mgrid[0:96, 0:128].astype(np.float32)
    img = np.stack([0.5 + 0.4 * np.sin(x / 3.0), 0.5 + 0.4 * np.cos(y / 4.0), 0.3 + 0.5 * x / 128], -1)
    return np.clip(img + 0.05 * rng.standard_normal(img.shape), 0, 1).astype(np.float32)


def _level_slices(info):
    ends = np.cumsum(info["levels"])
    return [slice(int(e - k), int(e)) for k, e in zip(info["levels"], ends)]


def test_strokes_shrink_level_by_level(textured):
    p = paint_levels(textured, fake_predict, strokes=3000, size=256, levels=3, threshold=0.0)
    assert len(p.info["levels"]) == 3 and all(k > 0 for k in p.info["levels"])
    radius = [p.strokes.radius[s].mean() for s in _level_slices(p.info)]
    assert radius[0] > radius[1] > radius[2]
    assert sum(p.info["levels"]) == len(p.strokes)
    assert p.strokes.meta["width"] == 256 and p.strokes.meta["height"] == 192  # aspect kept


def test_flat_photo_gets_strokes_only_at_level_0():
    flat = np.full((80, 120, 3), [0.3, 0.5, 0.7], np.float32)
    p = paint_levels(flat, fake_predict, strokes=1000, size=256, levels=3)
    assert p.info["levels"][0] > 0 and p.info["levels"][1:] == [0, 0]
    assert p.info["l1"] < 0.01


def test_detailed_corner_gets_the_finest_strokes():
    img = np.full((128, 128, 3), 0.6, np.float32)
    yy, xx = np.mgrid[0:64, 0:64]
    img[:64, :64] = (((yy // 4) + (xx // 4)) % 2)[..., None] * 0.9 + 0.05  # a checkerboard, top-left
    p = paint_levels(img, fake_predict, strokes=2000, size=256, levels=3)
    fine = p.strokes.control[_level_slices(p.info)[2]]
    assert len(fine) > 0
    centre = fine.mean(1)  # (k, 2) px on the 256 canvas
    assert np.all(centre < 128 + 256 / 4 / 10 * 2)  # inside the quarter, give or take two cells
    assert np.mean(np.all(centre < 128, 1)) > 0.9


@pytest.mark.parametrize("budget", [1, 37, 299, 301, 700])
def test_budget_is_never_exceeded(textured, budget):
    p = paint_levels(textured, fake_predict, strokes=budget, size=256, levels=3, threshold=0.0)
    assert len(p.strokes) <= budget
    assert sum(p.info["levels"]) == len(p.strokes) == p.info["params"].shape[0]


def test_svg_and_stroke_records_render_the_painting(textured):
    p = paint_levels(textured, fake_predict, strokes=400, size=128, levels=2)
    ras = render_painting(p.strokes)
    assert ras.shape == (96, 128, 3)
    # the rasterizer from the stroke records reproduces the painting's own canvas (its L1)
    tgt = torch.nn.functional.interpolate(torch.from_numpy(textured.transpose(2, 0, 1))[None], size=(96, 128),
                                          mode="area")[0].numpy().transpose(1, 2, 0)
    assert np.abs(ras - tgt).mean() == pytest.approx(p.info["l1"], abs=2e-3)
    cairosvg = pytest.importorskip("cairosvg")
    from PIL import Image

    svg = painting_svg(p.strokes, 256)
    big = render_painting(p.strokes, 256)
    png = cairosvg.svg2png(bytestring=svg.encode(), output_width=big.shape[1], output_height=big.shape[0])
    ren = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), np.float32) / 255
    assert svg.count("<path") == len(p.strokes)
    assert np.abs(ren - big).mean() < 0.04


def test_same_seed_same_svg(textured):
    a = paint_levels(textured, fake_predict, strokes=300, size=128, levels=2, seed=3)
    b = paint_levels(textured, fake_predict, strokes=300, size=128, levels=2, seed=3)
    assert painting_svg(a.strokes) == painting_svg(b.strokes)
    assert a.info["levels"] == b.info["levels"]


def test_finetune_keeps_the_count_and_does_not_hurt(textured):
    a = paint_levels(textured, fake_predict, strokes=200, size=64, levels=2)
    b = paint_levels(textured, fake_predict, strokes=200, size=64, levels=2, finetune_steps=5)
    assert len(b.strokes) == len(a.strokes) and b.info["levels"] == a.info["levels"]
    assert b.info["l1"] <= a.info["l1"] + 1e-3


@pytest.mark.parametrize("kw", [dict(strokes=0), dict(strokes=1.5), dict(size=8), dict(levels=0), dict(levels=7),
                                dict(threshold=-0.1), dict(threshold=float("nan")), dict(growth=0),
                                dict(solve_size=4), dict(finetune_steps=-1), dict(brush="wet"), dict(seed=-1),
                                dict(cells=0), dict(finetune_steps=2, size=2048)])
def test_bad_arguments_raise(textured, kw):
    with pytest.raises(ValueError):
        paint_levels(textured, fake_predict, **kw)


def test_bad_photo_and_predictor_raise(textured):
    with pytest.raises(ValueError, match="predict"):
        paint_levels(textured, None)
    with pytest.raises(ValueError):
        paint_levels(textured[..., 0], fake_predict)  # gray
    with pytest.raises(ValueError, match="predict"):
        paint_levels(textured, lambda x: torch.zeros(x.shape[0], 5, 12), strokes=10, size=64)
    with pytest.raises(ValueError, match="non-finite"):
        paint_levels(textured, lambda x: torch.full((x.shape[0], 5, 13), float("nan")), strokes=10, size=64)


@pytest.fixture(scope="module")
def shipped():
    gan = pytest.importorskip("gan")
    if not Path(gan.DEFAULT_PAINTER).is_file():
        pytest.skip("the shipped painter weights are missing")
    net, _ = gan.cached_painter(gan.DEFAULT_PAINTER)
    return net.eval()


def test_shipped_network_levels_shrink_and_help(shipped, textured):
    one = paint_levels(textured, shipped, strokes=900, size=256, levels=1)
    two = paint_levels(textured, shipped, strokes=900, size=256, levels=2, threshold=0.0)
    assert one.info["levels"] == [300]
    assert len(two.strokes) <= 900 and two.info["levels"][1] > 0
    r0, r1 = (two.strokes.radius[s].mean() for s in _level_slices(two.info))
    assert r0 > r1
    assert two.info["l1"] < one.info["l1"]


def test_shipped_network_flat_photo(shipped):
    flat = np.full((100, 150, 3), [0.8, 0.4, 0.2], np.float32)
    p = paint_levels(flat, shipped, strokes=1000, size=256, levels=2)
    assert p.info["levels"][1] == 0 and p.info["l1"] < 0.02


def test_each_levels_own_steps_lower_the_error_and_estimate_the_time(shipped, textured):
    seen = []
    base = paint_levels(textured, shipped, strokes=600, size=256, levels=3)
    tuned = paint_levels(textured, shipped, strokes=600, size=256, levels=3, level_steps=3, estimate=seen.append)
    assert sum(tuned.info["levels"]) <= 600 and tuned.info["levels"][0] == base.info["levels"][0]
    assert tuned.info["l1"] < base.info["l1"]
    assert len(seen) == 1 and seen[0] > 0
    with pytest.raises(ValueError, match="level_steps"):
        paint_levels(textured, shipped, strokes=10, size=64, level_steps=-1)
