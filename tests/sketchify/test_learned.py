"""The ``learned`` style and ``sketchify train`` (with tiny, freshly made checkpoints)."""

import numpy as np
import pytest
from PIL import Image

torch = pytest.importorskip("torch")

import sketchify  # noqa: E402
from gan import UNetTranslator, init_weights, input_channels, save_translator  # noqa: E402
from test_cli import run  # noqa: E402

import vectorize  # noqa: E402


@pytest.fixture
def tiny_model(tmp_path):
    net = init_weights(UNetTranslator(input_channels(True), base=4, depth=2),
                       generator=torch.Generator().manual_seed(0)).eval()
    with torch.no_grad():  # no sparse-ink prior: the untrained outline sits near 0.5
        net.outline_head.bias.fill_(0.0)
    return save_translator(tmp_path / "tiny.pt", net, use_stage_a=True)


def test_learned_style_draws_with_a_given_model(photo, tiny_model):
    ink, rendered, name, params = sketchify.sketch(photo, style="learned", model=str(tiny_model))
    assert name == "learned" and ink.shape == photo.shape[:2]
    assert ink.dtype == np.float32 and 0 <= ink.min() and ink.max() <= 1
    np.testing.assert_allclose(rendered, 1 - ink)


def test_learned_style_errors_are_clear(photo, tmp_path):
    with pytest.raises(ValueError, match="model file not found"):
        sketchify.sketch(photo, style="learned", model=str(tmp_path / "none.pt"))
    with pytest.raises(ValueError, match="line_low"):
        sketchify.sketch(photo, style="learned", model=str(tmp_path / "none.pt"), line_low=0.9, line_high=0.1)


def test_learned_vector_output_is_refined_by_default(tmp_path, photo):
    pytest.importorskip("gan").DEFAULT_MODEL.exists() or pytest.skip("no shipped model")
    src = tmp_path / "p.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(src)
    out = tmp_path / "o.svg"
    r = run(str(src), "-o", str(out), "--style", "learned")  # the shipped model
    assert r.returncode == 0, r.stderr
    out0 = tmp_path / "o0.svg"
    r = run(str(src), "-o", str(out0), "--style", "learned", "--refine-steps", "0")
    assert r.returncode == 0, r.stderr
    strokes, strokes0 = vectorize.read_svg(out)[0], vectorize.read_svg(out0)[0]
    assert len(strokes0) > 0
    # the default (refined against the network's outline) moves the fitted strokes
    assert out.read_text() != out0.read_text()
    assert sketchify.DEFAULT_REFINE_STEPS["learned"] > 0


def test_cli_missing_model_fails_before_work(tmp_path, photo):
    src = tmp_path / "p.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(src)
    r = run(str(src), "-o", str(tmp_path / "o.png"), "--style", "learned", "--set", "model=/nope.pt")
    assert r.returncode == 2 and "model file not found" in r.stderr


def test_cli_train_writes_a_usable_model(tmp_path, photo):
    d = tmp_path / "pairs"
    (d / "photos").mkdir(parents=True)
    (d / "sketches").mkdir()
    for i in range(3):
        Image.fromarray((photo[:64, :64] * 255).astype(np.uint8)).save(d / "photos" / f"{i}.png")
        sk = (255 - (sketchify.sketch(photo[:64, :64], style="ink").ink * 255)).astype(np.uint8)
        Image.fromarray(sk).save(d / "sketches" / f"{i}.png")
    r = run("train", "--pairs", str(d), "--pairs-target", "outline", "--base", "4", "--depth", "2", "--crop", "32",
            "--batch", "2", "--steps", "3", "--w-gan", "0", "--perceptual", "none", "--threads", "1",
            "--out", str(tmp_path / "run"))
    assert r.returncode == 0, r.stderr
    ink = sketchify.sketch(photo, style="learned", model=str(tmp_path / "run" / "model.pt")).ink
    assert ink.shape == photo.shape[:2]
    r = run("train", "--steps", "0", "--pairs", str(d), "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "steps" in r.stderr


def test_default_style_follows_the_measurement(monkeypatch):
    import gan

    assert sketchify.default_style() == ("learned" if gan.DEFAULT_MODEL.exists() else "ink")
    monkeypatch.setattr(gan._model, "DEFAULT_MODEL", gan.DEFAULT_MODEL.with_name("absent.pt"))
    monkeypatch.setattr(gan, "DEFAULT_MODEL", gan.DEFAULT_MODEL.with_name("absent.pt"), raising=False)
    assert sketchify.default_style() == "ink"
