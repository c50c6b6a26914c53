"""The ``learned`` style and ``sketchify train`` (with tiny, freshly made checkpoints)."""

import numpy as np
import pytest
from PIL import Image

torch = pytest.importorskip("torch")

import sketchify  # noqa: E402
from gan import PiDiNet, UNetTranslator, init_weights, input_channels, save_edges, save_translator  # noqa: E402
from test_cli import run  # noqa: E402

import vectorize  # noqa: E402


@pytest.fixture
def tiny_model(tmp_path):
    net = init_weights(UNetTranslator(input_channels(True), base=4, depth=2),
                       generator=torch.Generator().manual_seed(0)).eval()
    with torch.no_grad():  # no sparse-ink prior: the untrained outline sits near 0.5
        net.outline_head.bias.fill_(0.0)
    return save_translator(tmp_path / "tiny.pt", net, use_stage_a=True)


@pytest.fixture
def tiny_edges(tmp_path):
    torch.manual_seed(0)
    return save_edges(tmp_path / "tiny_edges.pt", PiDiNet(width=4, dil=4))


def test_learned_style_draws_with_given_models(photo, tiny_model, tiny_edges):
    ink, rendered, name, params = sketchify.sketch(photo, style="learned", edges=str(tiny_edges))
    assert name == "learned" and ink.shape == photo.shape[:2]
    assert ink.dtype == np.float32 and 0 <= ink.min() and ink.max() <= 1
    np.testing.assert_allclose(rendered, 1 - ink)
    ink2 = sketchify.sketch(photo, style="learned-pencil", edges=str(tiny_edges), model=str(tiny_model)).ink
    lines2 = sketchify.sketch(photo, style="learned-pencil", edges=str(tiny_edges), model=str(tiny_model),
                              tone_weight=0.0).ink
    assert ink2.shape == photo.shape[:2] and ink2.mean() > lines2.mean()  # the tone adds graphite


def test_learned_pencil_takes_the_tone_from_the_shared_encoder(photo, tmp_path, monkeypatch):
    """An outline checkpoint with a tone head gives learned-pencil its tone (no translator is
    loaded); ``model=`` still picks a v1 translator's tone."""
    import gan

    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4)
    head = net.add_tone_head(width=4)
    with torch.no_grad():
        head.out.bias.fill_(2.0)  # a dark tone: sigmoid(2) = 0.88 ink, far from any line map
    p = save_edges(tmp_path / "edges_tone.pt", net)
    plain = dict(texture="flat", photo_detail=0.0, line_weight=1.0)  # the tone head's own tone, full lines
    lines = sketchify.sketch(photo, style="learned-pencil", edges=str(p), tone_weight=0.0, **plain).ink

    def no_translator(*a, **k):
        raise AssertionError("the translator must not be loaded")

    monkeypatch.setattr(gan, "cached_translator", no_translator)
    ink = sketchify.sketch(photo, style="learned-pencil", edges=str(p), **plain).ink
    det = gan.cached_edge_detector(str(p))
    _, tone = det.sketch(photo)
    want = 1.0 - (1.0 - lines) * (1.0 - 0.9 * tone)
    np.testing.assert_allclose(ink, want, atol=1e-5)
    assert ink.mean() > lines.mean() + 0.3


def test_learned_style_errors_are_clear(photo, tmp_path):
    with pytest.raises(ValueError, match="edges='.*none.pt': no such file"):
        sketchify.sketch(photo, style="learned", edges=str(tmp_path / "none.pt"))
    with pytest.raises(ValueError, match="model='.*none.pt': no such file"):
        sketchify.sketch(photo, style="learned-pencil", model=str(tmp_path / "none.pt"))
    with pytest.raises(ValueError, match="line_low"):
        sketchify.sketch(photo, style="learned", line_low=0.9, line_high=0.1)
    with pytest.raises(ValueError, match="multiscale"):
        sketchify.sketch(photo, style="learned", multiscale="maybe")
    (tmp_path / "junk.pt").write_bytes(b"junk")
    with pytest.raises(ValueError, match="junk.pt"):
        sketchify.sketch(photo, style="learned", edges=str(tmp_path / "junk.pt"))


needs_shipped = pytest.mark.skipif(not __import__("gan").DEFAULT_EDGES.exists(), reason="no shipped outline model")


@needs_shipped
def test_a_dark_disc_is_one_closed_stroke():
    """The shipped outline network on a synthetic photo of a dark disc draws one closed stroke."""
    y, x = np.mgrid[0:160, 0:200].astype(np.float32)
    photo = np.full((160, 200, 3), 0.85, np.float32)
    photo[np.hypot(y - 80, x - 100) < 45] = 0.15
    strokes, ink = sketchify.vectorize(photo, style="learned")
    chains = strokes.chains()
    assert len(chains) == 1, [len(c) for c in chains]
    ctrl = strokes.control[chains[0]]
    start, end = ctrl[0, 0], ctrl[-1, 2]
    assert np.hypot(*(start - end)) < 4.5  # closed, to within about two line widths
    t = np.linspace(0, 1, 9)[None, :, None]
    pts = ((1 - t) ** 2 * ctrl[:, None, 0] + 2 * (1 - t) * t * ctrl[:, None, 1] + t**2 * ctrl[:, None, 2]).reshape(-1, 2)
    r = np.hypot(pts[:, 0] - 100, pts[:, 1] - 80)
    assert np.all(np.abs(r - 45) < 6)  # on the disc's rim


@needs_shipped
def test_learned_svg_is_not_refined_by_default_and_refines_on_request(tmp_path, photo):
    src = tmp_path / "p.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(src)
    out = tmp_path / "o.svg"
    r = run(str(src), "-o", str(out), "--style", "learned")  # the shipped models
    assert r.returncode == 0, r.stderr
    out3 = tmp_path / "o3.svg"
    r = run(str(src), "-o", str(out3), "--style", "learned", "--refine-steps", "3")
    assert r.returncode == 0, r.stderr
    assert len(vectorize.read_svg(out)[0]) > 0
    assert out.read_text() != out3.read_text()  # refinement moves the fitted strokes
    assert sketchify.DEFAULT_REFINE_STEPS["learned"] == 0  # measured: it does not earn its time


def test_cli_missing_model_fails_before_work(tmp_path, photo):
    src = tmp_path / "p.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(src)
    r = run(str(src), "-o", str(tmp_path / "o.png"), "--style", "learned", "--set", "edges=/nope.pt")
    assert r.returncode == 2 and "no such file" in r.stderr and "/nope.pt" in r.stderr
    assert not (tmp_path / "o.png").exists()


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
    ink = sketchify.sketch(photo, style="learned-pencil", model=str(tmp_path / "run" / "model.pt")).ink
    assert ink.shape == photo.shape[:2]
    r = run("train", "--steps", "0", "--pairs", str(d), "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "steps" in r.stderr


def test_default_style_follows_the_measurement(photo):
    """learned wins the BSDS val drawings and the CUFS edge F against ink (docs/results.md,
    "Portraits"): with torch it is the default of the CLI, sketchify.sketch() and the web page."""
    assert sketchify.default_style() == "learned"
    assert sketchify.sketch(photo).style == "learned"


def test_learned_nms_option(photo, tiny_edges):
    """``nms`` picks the thinning of the drawn outline; a wrong name is a clear error."""
    a = sketchify.sketch(photo, style="learned", edges=str(tiny_edges), line_low=0.05, line_high=0.1).ink
    b = sketchify.sketch(photo, style="learned", edges=str(tiny_edges), line_low=0.05, line_high=0.1,
                         nms="gradient").ink
    assert a.shape == b.shape == photo.shape[:2] and not np.array_equal(a, b)
    with pytest.raises(ValueError, match="nms"):
        sketchify.sketch(photo, style="learned", edges=str(tiny_edges), nms="canny")
