import dataclasses
import warnings

import numpy as np
import pytest

import painting
from painting import BRUSHES, Brush, PaintParams, guidance_every


def test_brushes_are_named_records():
    assert set(BRUSHES) == {"smooth", "medium", "coarse", "short", "thin", "short-thin", "noisy"}
    assert all(isinstance(b, Brush) for b in BRUSHES.values())
    assert BRUSHES["coarse"].guidance is None and BRUSHES["short-thin"].shapes == ("length", "radius")
    assert BRUSHES["noisy"].noise == 0.05 and BRUSHES["medium"].shapes == ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        BRUSHES["medium"].noise = 1.0
    assert painting.PAINT_STYLES is BRUSHES  # the old name


def test_guidance_every():
    assert guidance_every("smooth", 300) == 1 and guidance_every("medium", 300) == 6
    assert guidance_every("coarse", 300) == 300 and guidance_every("medium", 10) == 1


def test_paint_params_style_is_a_deprecated_alias():
    with pytest.warns(DeprecationWarning, match="brush"):
        p = PaintParams(style="coarse")
    assert p == PaintParams(brush="coarse")
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="style"):
        PaintParams(style="cubist")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert PaintParams(brush="thin").replace(strokes=3).brush == "thin"


def test_painting_imports_without_torch_work():
    # the settings need no torch: checking a run's options is cheap
    assert painting.check_render_size(64, aspect=0.5) == (64, None)
    with pytest.raises(ValueError, match="width"):
        painting.check_render_size(20000)


def test_sketchify_paint_style_is_a_deprecated_alias(photo):
    pytest.importorskip("torch")
    import sketchify

    small = photo[:24, :32]
    new = sketchify.paint(small, strokes=4, size=16, steps=2, brush="coarse", backend="torch")
    with pytest.warns(DeprecationWarning, match="brush"):
        old = sketchify.paint(small, strokes=4, size=16, steps=2, style="coarse", backend="torch")
    np.testing.assert_array_equal(new.strokes.control, old.strokes.control)
    assert new.strokes.meta["brush"] == "coarse"
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="style"):
        sketchify.paint(small, style="cubist")


def test_painter_loss_is_the_mean_guidance():
    torch = pytest.importorskip("torch")
    g = torch.Generator().manual_seed(0)
    params = torch.rand(2, 9, 13, generator=g)
    photos = torch.rand(2, 3, 16, 16, generator=g)
    got = painting.painter_loss(params, photos, every=3, backend="torch")
    want = 0
    for p, x in zip(params, photos):
        want = want + painting.paint_guidance(*painting.params_to_strokes(p, 16, 16), x[None], every=3,
                                              backend="torch")[1]
    assert float(got) == pytest.approx(float(want / 2), rel=1e-6)


def test_train_painter_owns_its_loss(tmp_path, photo):
    torch = pytest.importorskip("torch")
    from gan import PainterConfig, load_painter, train_painter
    from sketchcore import save_image

    (tmp_path / "photos").mkdir()
    save_image(tmp_path / "photos" / "a.png", photo)
    cfg = PainterConfig(photos=str(tmp_path / "photos"), out=str(tmp_path / "run"), strokes=6, width=4,
                        size=32, batch=2, steps=2, save_every=1, style="coarse")
    last = train_painter(cfg, progress=False)
    assert last["step"] == 2 and np.isfinite(last["loss"])
    net, meta = load_painter(tmp_path / "run" / "painter.pt")
    assert net.strokes == 6 and meta["step"] == 2
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["config.json", "last.pt", "log.jsonl",
                                                                    "painter.pt"]
    with pytest.raises(ValueError, match="style must be one of"):
        PainterConfig(photos="x", style="cubist")
    assert torch.is_tensor(net(torch.rand(1, 3, 32, 32)))




def test_paint_estimates_its_time_once_from_its_first_steps():
    import painting
    from painting._optimize import _remaining

    img = np.random.default_rng(0).random((24, 32, 3)).astype(np.float32)
    seen = []
    painting.paint(img, painting.PaintParams(strokes=8, size=32, steps=12), estimate=seen.append)
    assert len(seen) == 1 and seen[0] > 0
    # the coarse steps' pace, times the pixel ratio for the fine ones
    assert _remaining(3.0, 3, 10, 5, 4.0) == pytest.approx(5 * 1.0 + 5 * 4.0)
    assert _remaining(3.0, 3, 10, 0, 1.0) == pytest.approx(10.0)
    assert _remaining(6.0, 6, 10, 5, 4.0) == pytest.approx(10.0)  # timed on fine steps already
