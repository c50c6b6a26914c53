"""The painter network's training internals (gan.painter.trainer): its photo batches, the loss
canvas, resuming and widening a run. Moved here from tests/painting and tests/sketchify so that
only gan's own tests reach gan's private functions."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gan import PainterNet, load_painter  # noqa: E402


@pytest.fixture
def photo_file(tmp_path, photo):
    from sketchcore import save_image

    p = tmp_path / "photo.png"
    save_image(p, photo)
    return p


def test_painter_photos_from_several_folders(tmp_path, photo):
    import os

    pytest.importorskip("torch")
    from gan.painter.trainer import _photo_batches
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
    from gan.painter.trainer import _photo_batches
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


def test_painter_loss_renders_on_the_smaller_loss_canvas():
    """PainterConfig.loss_size: the network sees the full photo, the loss its area-resized copy;
    a nonsense size is refused."""
    from gan import PainterConfig
    from gan.painter.trainer import _train_step

    seen = []

    def loss_fn(params, target):
        seen.append((tuple(params.shape), tuple(target.shape)))
        return params.mean()

    net = PainterNet(strokes=8, decoder="grid", width=4, size=32)
    opt = torch.optim.Adam(net.parameters(), 1e-3)
    _train_step(net, opt, loss_fn, torch.rand(2, 3, 32, 32), 16)
    _train_step(net, opt, loss_fn, torch.rand(2, 3, 32, 32), 0)
    assert seen == [((2, 8, 13), (2, 3, 16, 16)), ((2, 8, 13), (2, 3, 32, 32))]
    with pytest.raises(ValueError, match="loss_size"):
        PainterConfig(photos="x", loss_size=3)


def test_resumed_painter_run_uses_its_new_learning_rate(tmp_path, photo_file):
    """Resuming from last.pt keeps the weights, the step and Adam's moments, but the learning
    rate is the resumed run's (a run that lowers --lr for its last phase gets the lower one)."""
    from gan import PainterConfig, train_painter
    from gan.painter.trainer import _start

    d = tmp_path / "photos"
    d.mkdir()
    (d / "0.png").write_bytes(photo_file.read_bytes())
    cfg = PainterConfig(photos=str(d), out=str(tmp_path / "run"), strokes=8, decoder="grid", width=4, size=32,
                        batch=2, steps=2, save_every=2, threads=1)
    train_painter(cfg, progress=False)
    net, opt, step = _start(PainterConfig(**{**cfg.__dict__, "lr": 1e-5, "steps": 4}), tmp_path / "run")
    assert step == 2 and opt.param_groups[0]["lr"] == 1e-5
    assert any(len(s) for s in opt.state.values())  # the moments came back
    # without last.pt (not committed), the run goes on from painter.pt's weights and step
    (tmp_path / "run" / "last.pt").unlink()
    net2, opt2, step2 = _start(PainterConfig(**{**cfg.__dict__, "steps": 4}), tmp_path / "run")
    assert step2 == 2 and not opt2.state
    saved, _ = load_painter(tmp_path / "run" / "painter.pt")
    assert all(torch.equal(a, b) for a, b in zip(net2.state_dict().values(), saved.state_dict().values()))
    with pytest.raises(ValueError, match="width"):
        _start(PainterConfig(**{**cfg.__dict__, "width": 8}), tmp_path / "run")


def test_widened_painter_paints_the_same_strokes(tmp_path, photo_file):
    """grow_painter widens the encoder without changing the strokes (eval and training mode,
    after real batch statistics); a run started with --init from a narrower checkpoint begins
    from that function, and bad --init checkpoints are refused."""
    from gan import PainterConfig, PainterNet, grow_painter, save_painter
    from gan.painter.trainer import _start

    torch.manual_seed(0)
    small = PainterNet(12, "grid", width=4, size=32)
    small.train()
    with torch.no_grad():
        for _ in range(3):  # running statistics that are not the defaults
            small(torch.rand(4, 3, 32, 32))
    x = torch.rand(2, 3, 40, 30)
    big = grow_painter(small, 6)
    assert sum(p.numel() for p in big.parameters()) > sum(p.numel() for p in small.parameters())
    with torch.no_grad():
        for mode in (False, True):
            small.train(mode), big.train(mode)
            assert torch.allclose(small(x), big(x), atol=1e-5)
        noisy = grow_painter(small.eval(), 6, noise=0.1).eval()
        assert not torch.allclose(small(x), noisy(x), atol=1e-5)  # noise really perturbs it
    with pytest.raises(ValueError, match="only grow"):
        grow_painter(small, 3)
    with pytest.raises(ValueError, match="grid"):
        grow_painter(PainterNet(12, "fc", width=4, size=32), 6)
    ck = save_painter(tmp_path / "small.pt", small.eval())
    d = tmp_path / "photos"
    d.mkdir()
    (d / "0.png").write_bytes(photo_file.read_bytes())
    cfg = PainterConfig(photos=str(d), out=str(tmp_path / "run"), strokes=12, decoder="grid", width=6, size=32,
                        threads=1, init=str(ck), init_noise=0.0)
    net, opt, step = _start(cfg, tmp_path / "run")
    with torch.no_grad():
        assert step == 0 and net.width == 6 and torch.allclose(small(x), net.eval()(x), atol=1e-5)
        # the default noise moves the strokes a little (so the copies can learn apart), not a lot
        moved = _start(PainterConfig(**{**cfg.__dict__, "init_noise": 0.01}), tmp_path / "run")[0].eval()(x)
        assert 0 < float((moved - small(x)).abs().max()) < 0.1
    with pytest.raises(ValueError, match="12-stroke"):
        _start(PainterConfig(**{**cfg.__dict__, "strokes": 8}), tmp_path / "run")
    with pytest.raises(ValueError, match="init_noise"):
        PainterConfig(photos="x", init_noise=-1)
