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


def test_painter_photos_from_several_folders(tmp_path, photo):
    import os

    pytest.importorskip("torch")
    from gan._painter import _photo_batches
    from sketchcore import save_image

    for d, v in (("a", 0.0), ("b", 1.0)):
        (tmp_path / d).mkdir()
        save_image(tmp_path / d / "p.png", np.full((40, 40, 3), v, np.float32))
    batches = _photo_batches(os.pathsep.join([str(tmp_path / "a"), str(tmp_path / "b")]), 32, 16, 0)
    means = next(batches).mean(dim=(1, 2, 3)).numpy()
    assert {round(float(m)) for m in means} == {0, 1}  # photos from both folders
    with pytest.raises(FileNotFoundError):
        next(_photo_batches(str(tmp_path / "missing"), 32, 2, 0))


def test_painter_whole_photo_crops(tmp_path):
    """crop_min=1 gives the whole photo resized to size x size (as the network sees a photo
    when it paints); the old crops (crop_min=0) are zoomed-in squares of it."""
    pytest.importorskip("torch")
    import cv2

    from gan import PainterConfig
    from gan._painter import _photo_batches
    from sketchcore import save_image

    (tmp_path / "p").mkdir()
    # a 60 x 90 photo: left third black, the rest a horizontal ramp
    im = np.tile(np.linspace(0, 1, 90, dtype=np.float32), (60, 1))
    im[:, :30] = 0
    save_image(tmp_path / "p" / "a.png", np.dstack([im] * 3))
    whole = next(_photo_batches(str(tmp_path / "p"), 32, 4, 0, crop_min=1.0)).numpy()
    want = cv2.resize(cv2.resize(im, (96, 64), interpolation=cv2.INTER_AREA), (32, 32), interpolation=cv2.INTER_AREA)
    for x in whole:  # every crop is the whole photo, maybe mirrored
        g = x[0]
        assert min(np.abs(g - want).max(), np.abs(g[:, ::-1] - want).max()) < 0.02
    # partial crops: each side between 60% and 100% of the photo, so some columns stay black
    # or some of the ramp is cut away; never all the same crop
    part = next(_photo_batches(str(tmp_path / "p"), 32, 16, 1, crop_min=0.6)).numpy()
    assert part.shape == (16, 3, 32, 32) and len({round(float(x.mean()), 3) for x in part}) > 4
    old = next(_photo_batches(str(tmp_path / "p"), 32, 4, 0)).numpy()  # 32 px squares of a 40 x 60 photo
    assert old.shape == (4, 3, 32, 32)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="crop_min"):
            PainterConfig(photos="x", crop_min=bad)
