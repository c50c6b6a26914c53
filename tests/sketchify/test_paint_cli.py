"""``sketchify paint`` / ``train-painter`` as a user runs them, and the painter network."""

import numpy as np
import pytest
from PIL import Image

torch = pytest.importorskip("torch")

import sketchify  # noqa: E402
from gan import PainterNet, load_painter  # noqa: E402
from test_cli import run  # noqa: E402


@pytest.fixture
def photo_file(tmp_path, photo):
    p = tmp_path / "photo.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(p)
    return p


def test_paint_png_svg_and_animation(tmp_path, photo_file):
    r = run("paint", str(photo_file), "-o", str(tmp_path / "p.png"), "--strokes", "16", "--size", "32",
            "--steps", "5", "--width", "128", "--animation", str(tmp_path / "a.gif"), "--frames-every", "4")
    assert r.returncode == 0, r.stderr
    assert Image.open(tmp_path / "p.png").size == (128, 96)  # 128 x 96 photo keeps its aspect
    gif = Image.open(tmp_path / "a.gif")
    assert gif.n_frames >= 4
    r = run("paint", str(photo_file), "-o", str(tmp_path / "p.svg"), "--strokes", "16", "--size", "32",
            "--steps", "5", "--style", "short-thin")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p.svg").read_text().count("<path") == 16


def test_paint_batch_continues_past_bad_file_and_rejects_nonsense(tmp_path, photo_file):
    d = tmp_path / "in"
    d.mkdir()
    (d / "a.png").write_bytes(photo_file.read_bytes())
    (d / "b.png").write_bytes(b"broken")
    r = run("paint", str(d), "-o", str(tmp_path / "out"), "--strokes", "9", "--size", "32", "--steps", "2")
    assert r.returncode == 1 and "b.png" in r.stderr
    assert (tmp_path / "out" / "a.png").exists()
    r = run("paint", str(photo_file), "-o", str(tmp_path / "x.png"), "--style", "cubist")
    assert r.returncode == 2
    r = run("paint", str(photo_file), "-o", str(tmp_path / "x.png"), "--strokes", "0")
    assert r.returncode == 2 and "strokes" in r.stderr
    r = run("paint", str(photo_file), "-o", str(tmp_path / "x.png"), "--perceptual", "vgg16")
    assert r.returncode == 2 and "--vgg-weights" in r.stderr


@pytest.mark.parametrize("decoder", ["fc", "lstm", "grid"])
def test_painter_network_shapes(decoder):
    net = PainterNet(strokes=20, decoder=decoder, width=8, size=64).eval()
    with torch.no_grad():
        out = net(torch.rand(2, 3, 50, 70))
    assert out.shape == (2, 20, 13) and float(out.min()) >= 0 and float(out.max()) <= 1
    full = PainterNet(strokes=4, width=64, size=128)
    feats = full.pool(full.layers(full.stem(torch.rand(1, 3, 128, 128))))
    assert feats.shape == (1, 512, 4, 4)  # the paper's 512 x 4 x 4 encoder output


def test_untrained_fc_painter_starts_with_small_strokes_on_a_grid():
    """An untrained D_FC network draws small strokes, one per grid cell (not 300 strokes as wide
    as the canvas, which made every training step composite every stroke at every pixel)."""
    torch.manual_seed(0)
    net = PainterNet(strokes=16, width=8, size=64).eval()
    with torch.no_grad():
        out = net(torch.rand(3, 3, 64, 64))
    assert float(out[..., 6:8].max()) < 0.2  # radius: half a cell (0.125) give or take the noise
    centres = out[..., 2:4]  # the middle control point
    cells = (centres * 4).floor().clamp(0, 3)
    idx = (cells[..., 1] * 4 + cells[..., 0]).long()
    for b in range(3):
        assert sorted(idx[b].tolist()) == list(range(16))


def test_untrained_grid_painter_paints_a_mosaic_of_its_cells():
    """The grid decoder, untrained: layer k's stroke of cell (i, j) sits on that cell's centre,
    half a cell wide, in the cell's mean colour; every stroke in range; 300 strokes = 3 x 10^2."""
    torch.manual_seed(0)
    net = PainterNet(strokes=300, decoder="grid", width=8, size=64).eval()
    assert net.grid == 10 and net.per_cell == 3
    x = torch.rand(2, 3, 64, 64)
    x[1] = torch.tensor([0.9, 0.2, 0.1])[:, None, None]  # a flat photo
    with torch.no_grad():
        out = net(x)
    assert out.shape == (2, 300, 13) and float(out.min()) >= 0 and float(out.max()) <= 1
    mid = out[..., 2:4].reshape(2, 3, 10, 10, 2)
    cy, cx = torch.meshgrid((torch.arange(10) + 0.5) / 10, (torch.arange(10) + 0.5) / 10, indexing="ij")
    assert float((mid - torch.stack([cx, cy], -1)).abs().max()) < 0.25 / 10  # within a quarter cell
    assert float((out[..., 6:8] - 0.05).abs().max()) < 0.02  # radius half a cell
    assert float((out[1, :, 10:13] - torch.tensor([0.9, 0.2, 0.1])).abs().max()) < 0.05
    cells = torch.nn.functional.adaptive_avg_pool2d(x[:1], 10)[0].flatten(1).t()
    assert float((out[0, :100, 10:13] - cells).abs().max()) < 0.05
    # 7 strokes: the first 7 of layer 0 (g = 2 cells a side, 3 per cell -> 12, cut to 7)
    small = PainterNet(strokes=7, decoder="grid", width=4, size=32).eval()
    assert small(torch.rand(1, 3, 32, 32)).shape == (1, 7, 13)
    with pytest.raises(ValueError, match="per_cell"):
        PainterNet(strokes=7, decoder="grid", per_cell=0)


def test_grid_painter_checkpoint_round_trips(tmp_path):
    from gan import save_painter

    torch.manual_seed(1)
    net = PainterNet(strokes=12, decoder="grid", width=4, size=32, per_cell=2).eval()
    p = save_painter(tmp_path / "g.pt", net, {"step": 5})
    back, meta = load_painter(p)
    x = torch.rand(1, 3, 32, 32)
    with torch.no_grad():
        assert torch.equal(net(x), back(x))
    assert back.per_cell == 2 and back.decoder == "grid" and meta["step"] == 5


def test_train_painter_then_paint_with_it(tmp_path, photo_file):
    d = tmp_path / "photos"
    d.mkdir()
    for i in range(2):
        (d / f"{i}.png").write_bytes(photo_file.read_bytes())
    r = run("train-painter", "--photos", str(d), "--out", str(tmp_path / "run"), "--strokes", "8",
            "--width", "4", "--size", "32", "--batch", "2", "--steps", "3", "--save-every", "3", "--threads", "1")
    assert r.returncode == 0, r.stderr
    net, meta = load_painter(tmp_path / "run" / "painter.pt")
    assert net.strokes == 8 and meta["step"] == 3
    p = sketchify.paint(str(photo_file), painter=str(tmp_path / "run" / "painter.pt"), size=32, finetune_steps=2)
    assert len(p.strokes) == 8
    # one pass: the network's own colours, and the least-squares colours of its shapes (default)
    ckpt = str(tmp_path / "run" / "painter.pt")
    own = sketchify.paint(str(photo_file), painter=ckpt, size=32, finetune_steps=0, painter_colours="network")
    solved = sketchify.paint(str(photo_file), painter=ckpt, size=32, finetune_steps=0)
    assert np.array_equal(own.strokes.control, solved.strokes.control)
    assert solved.info["l1"] < own.info["l1"]
    r = run("paint", str(photo_file), "-o", str(tmp_path / "p.png"), "--painter", ckpt, "--size", "32",
            "--painter-colours", "network")
    assert r.returncode == 0, r.stderr
    r = run("train-painter", "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "photos" in r.stderr


def test_painter_trained_on_solved_colours_gets_gradients_for_its_shapes_only():
    """PainterConfig.colours='solve': the loss paints the least-squares colours of the network's
    stroke shapes, which beat the untrained network's cell-mean colours; the gradient reaches
    the shapes, not the colour outputs; a nonsense value is refused."""
    from gan import PainterConfig, default_loss

    torch.manual_seed(0)
    net = PainterNet(strokes=12, decoder="grid", width=4, size=32, per_cell=3)
    yy, xx = torch.meshgrid(torch.linspace(0, 1, 32), torch.linspace(0, 1, 32), indexing="ij")
    photos = torch.stack([torch.stack([xx, yy, (xx > 0.5).float()]), torch.stack([yy, 1 - xx, xx * yy])])
    base = dict(photos="x", strokes=12, decoder="grid", width=4, size=32, style="coarse")
    own = default_loss(PainterConfig(**base))(net(photos), photos)
    params = net(photos)
    params.retain_grad()
    solved = default_loss(PainterConfig(**base, colours="solve"))(params, photos)
    solved.backward()
    assert solved.detach().item() < 0.97 * own.detach().item()
    assert float(params.grad[..., :10].abs().sum()) > 0
    assert float(params.grad[..., 10:].abs().sum()) == 0
    with pytest.raises(ValueError, match="colours"):
        PainterConfig(photos="x", colours="lstsq")


def test_shipped_painter_paints_300_strokes_in_one_pass(photo):
    """``painter="default"`` is the network in gan/weights (see its model card): 300 strokes of
    13 parameters in [0, 1] from one forward pass, with their least-squares colours."""
    from gan import DEFAULT_PAINTER

    net, meta = load_painter(DEFAULT_PAINTER)
    assert net.strokes == 300 and net.decoder == "grid" and meta["step"] > 0
    out = net.paint(photo)
    assert out.shape == (300, 13) and float(out.min()) >= 0 and float(out.max()) <= 1
    p = sketchify.paint(photo, painter="default", finetune_steps=0)
    assert len(p.strokes) == 300 and p.info["l1"] < 0.2
