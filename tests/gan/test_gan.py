import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gan import (CheckpointError, GANLoss, PatchDiscriminator, PerceptualLoss, TrainConfig,  # noqa: E402
                 Translator, UNetTranslator, VGG16Features, balanced_bce, folder_pairs, load_translator,
                 load_vgg16, make_input, save_translator, train, tv_loss)
from gan import STAGE_A_MAPS  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_translator_shapes_any_size():
    net = UNetTranslator(in_channels=8, base=4, depth=3).eval()
    out = net(torch.rand(2, 8, 37, 45))
    assert out["outline"].shape == (2, 1, 37, 45) and out["tone"].shape == (2, 1, 37, 45)
    assert float(out["outline"].detach().min()) >= 0 and float(out["tone"].detach().max()) <= 1
    with pytest.raises(ValueError, match="expected input"):
        net(torch.rand(1, 3, 32, 32))


def test_patch_discriminator_is_70px_patchgan():
    d = PatchDiscriminator(4, width=8)
    assert d(torch.rand(1, 3, 256, 256), torch.rand(1, 1, 256, 256)).shape == (1, 1, 30, 30)  # as pix2pix
    # receptive field: a change outside a 70x70 window leaves the centre logit unchanged
    d.eval()
    x = torch.rand(1, 3, 256, 256)
    y = torch.rand(1, 1, 256, 256)
    a = d(x, y)[0, 0, 15, 15]
    x2 = x.clone()
    x2[..., :60, :] = 0
    assert torch.allclose(a, d(x2, y)[0, 0, 15, 15])


def test_input_stacks_photo_and_stage_a_maps():
    img = np.random.default_rng(0).random((40, 50, 3)).astype(np.float32)
    x = make_input(img)
    assert x.shape == (3 + len(STAGE_A_MAPS), 40, 50) and x.dtype == np.float32
    np.testing.assert_allclose(x[:3], img.transpose(2, 0, 1))
    assert make_input(img, use_stage_a=False).shape == (3, 40, 50)


def test_gan_loss_modes_known_values():
    p = torch.tensor([[1.0, 0.0]])
    assert float(GANLoss("lsgan")(p, True)) == pytest.approx(0.5)
    assert float(GANLoss("lsgan")(p, False)) == pytest.approx(0.5)
    v = float(GANLoss("vanilla")(torch.zeros(3), True))
    assert v == pytest.approx(np.log(2))
    with pytest.raises(ValueError):
        GANLoss("wgan")


def test_tv_loss_known_value():
    x = torch.arange(4.0).view(1, 1, 1, 4).expand(1, 1, 3, 4)  # ramp along x: |dx| = 1, dy = 0
    assert float(tv_loss(x)) == pytest.approx(1.0)


def test_balanced_bce_prefers_the_right_answer():
    t = torch.zeros(1, 1, 16, 16)
    t[..., 8, :] = 1.0
    good = torch.where(t > 0, torch.tensor(6.0), torch.tensor(-6.0))
    assert float(balanced_bce(good, t)) < 0.1 * float(balanced_bce(-good, t))


def test_vgg_loader_messages_and_fake_state_dict(tmp_path):
    with pytest.raises(FileNotFoundError, match="--vgg-weights"):
        load_vgg16(None)
    with pytest.raises(FileNotFoundError, match="not found"):
        load_vgg16(tmp_path / "nope.pth")
    bad = tmp_path / "bad.pth"
    torch.save({"classifier.0.weight": torch.zeros(2, 2)}, bad)
    with pytest.raises(ValueError, match="not a torchvision VGG16"):
        load_vgg16(bad)
    junk = tmp_path / "junk.pth"
    junk.write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match="not a readable"):
        load_vgg16(junk)
    # a torchvision-format dict (features.N.*; half precision to keep the file small)
    ref = VGG16Features()
    sd = {k: v.half() for k, v in ref.state_dict().items() if k.startswith("features.")}
    sd["classifier.0.weight"] = torch.zeros(1)  # extra torchvision keys are ignored
    f = tmp_path / "vgg16.pth"
    torch.save(sd, f)
    net = load_vgg16(f)
    feats = net(torch.rand(1, 3, 32, 32))
    assert [t.shape[1] for t in feats] == [64, 128, 256, 512]
    assert not any(p.requires_grad for p in net.parameters())
    loss = PerceptualLoss("vgg16", f)(torch.rand(1, 1, 32, 32), torch.rand(1, 1, 32, 32))
    assert float(loss) > 0


def test_checkpoint_roundtrip_and_clear_errors(tmp_path):
    net = UNetTranslator(8, base=4, depth=2).eval()
    p = save_translator(tmp_path / "m.pt", net, use_stage_a=True, extra={"val": {"x": 1.0}})
    net2, meta = load_translator(p)
    x = torch.rand(1, 8, 20, 24)
    with torch.no_grad():
        assert torch.equal(net(x)["outline"], net2(x)["outline"])
    assert meta["val"] == {"x": 1.0} and meta["arch"]["base"] == 4
    with pytest.raises(CheckpointError, match="not found"):
        load_translator(tmp_path / "missing.pt")
    (tmp_path / "corrupt.pt").write_bytes(b"\x00garbage")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_translator(tmp_path / "corrupt.pt")
    torch.save({"some": "dict"}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="not a sketchify"):
        load_translator(tmp_path / "other.pt")
    tr = Translator(p)
    out = tr(np.random.default_rng(0).random((20, 24, 3)).astype(np.float32))
    assert out["outline"].shape == (20, 24)


def _tiny_pairs(root: Path, n: int = 6):
    from PIL import Image

    rng = np.random.default_rng(0)
    (root / "photos").mkdir(parents=True)
    (root / "sketches").mkdir()
    for i in range(n):
        img = np.full((48, 48, 3), rng.uniform(0.6, 0.9), np.float32)
        r, c = rng.integers(8, 24, 2)
        img[r : r + 16, c : c + 16] = rng.uniform(0.0, 0.3, 3)
        img += rng.normal(0, 0.03, img.shape).astype(np.float32)
        sk = np.ones((48, 48), np.float32)
        sk[r : r + 16, c : c + 16] = 0.4  # the artist shades the square
        Image.fromarray((img.clip(0, 1) * 255).astype(np.uint8)).save(root / "photos" / f"{i}.png")
        Image.fromarray((sk * 255).astype(np.uint8)).save(root / "sketches" / f"{i}.png")


def test_a_few_training_steps_lower_the_loss(tmp_path):
    # Overfit one fixed batch: a single 48x48 pair, cropped whole (crop == image size), so every
    # step sees the same data and the tone L1 falls by a large factor: 0.22 -> 0.004 (~55x) in
    # 300 steps (~2 s); over training seeds 0-7 the worst run still fell ~8x (ratio 0.13), so
    # the bound below holds with a wide margin on any CPU or library version. The old setting
    # (6 pairs, random 32 px crops, 40 steps) fell only ~1.7x and was flaky at 0.6.
    _tiny_pairs(tmp_path / "pairs", 1)
    steps = 300
    cfg = TrainConfig(out=str(tmp_path / "run"), pairs=str(tmp_path / "pairs"), base=4, depth=2, crop=48,
                      batch=1, steps=steps, lr=1e-2, w_gan=0, perceptual="none", w_tv=0, val_every=steps,
                      save_every=steps, threads=1, seed=0)
    pairs = folder_pairs(tmp_path / "pairs")

    def tone_l1(net):
        net.eval()
        with torch.no_grad():
            errs = [float((net(torch.from_numpy(make_input(p.photo))[None])["tone"][0, 0]
                           - torch.from_numpy(p.tone)).abs().mean()) for p in pairs]
        return float(np.mean(errs))

    from gan import init_weights

    start = init_weights(UNetTranslator(8, 4, 2), generator=torch.Generator().manual_seed(0))
    before = tone_l1(start)
    train(cfg, progress=False)
    after = tone_l1(load_translator(tmp_path / "run" / "model.pt")[0])
    assert before > 0.1  # an untrained net is far off, so the ratio below means something
    assert after < 0.5 * before, (before, after)
    assert json.loads((tmp_path / "run" / "config.json").read_text())["steps"] == steps
    assert (tmp_path / "run" / f"samples_{steps:06d}.png").exists()
    # resume: asking for more steps continues from where it stopped
    cfg2 = TrainConfig(**{**cfg.__dict__, "steps": steps + 5})
    train(cfg2, progress=False)
    blob = torch.load(tmp_path / "run" / "last.pt", weights_only=False)
    assert blob["step"] == steps + 5
    assert len((tmp_path / "run" / "log.jsonl").read_text().splitlines()) == 2


def test_gan_and_feature_matching_steps_run(tmp_path):
    _tiny_pairs(tmp_path / "pairs", 4)
    cfg = TrainConfig(out=str(tmp_path / "run"), pairs=str(tmp_path / "pairs"), base=4, depth=2, crop=32,
                      batch=2, steps=3, disc_width=8, val_every=3, save_every=3, threads=1)
    train(cfg, progress=False)
    assert (tmp_path / "run" / "model.pt").exists()


def test_config_validation():
    with pytest.raises(ValueError, match="no training data"):
        TrainConfig()
    with pytest.raises(ValueError, match="crop"):
        TrainConfig(pairs="x", crop=100, depth=4)
    with pytest.raises(ValueError, match="disc-features"):
        TrainConfig(pairs="x", w_gan=0)


def test_ddp_two_cpu_processes_gloo(tmp_path):
    _tiny_pairs(tmp_path / "pairs", 4)
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_port", "29517",
           "-m", "gan.train", "--pairs", str(tmp_path / "pairs"), "--base", "4", "--depth", "2", "--crop", "32",
           "--batch", "2", "--steps", "4", "--w-gan", "0", "--perceptual", "none", "--val-every", "4",
           "--save-every", "4", "--threads", "1", "--out", str(tmp_path / "ddp")]
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    blob = torch.load(tmp_path / "ddp" / "last.pt", weights_only=False)
    assert blob["step"] == 4
    assert (tmp_path / "ddp" / "model.pt").exists()


def test_synthetic_scene_is_reproducible_with_targets():
    pytest.importorskip("pyvista")
    from gan.synth import render_scene

    a = render_scene(3, size=64)
    b = render_scene(3, size=64)
    photo, outline, tone = a
    assert photo.shape == (64, 64, 3) and outline.shape == tone.shape == (64, 64)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert 0 < outline.mean() < 0.3  # some silhouette / crease lines, mostly paper
    assert set(np.unique(outline)) <= {0.0, 1.0}
    assert tone.max() > 0.05  # shading on the objects
