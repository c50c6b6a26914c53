"""The outline network on ONNX Runtime: the shipped export is current and gives PyTorch's maps,
a stale export is never used, the backend choice says what to install, and the learned style
runs without importing torch."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

ort = pytest.importorskip("onnxruntime")
torch = pytest.importorskip("torch")

import gan  # noqa: E402
from gan.edges.runtime import GRAPHS, graph_file  # noqa: E402



@pytest.fixture(scope="module")
def photo():
    from skimage import data, transform

    return transform.resize(data.astronaut(), (201, 251), anti_aliasing=True).astype(np.float32)


def test_the_shipped_export_is_of_the_shipped_checkpoint():
    assert gan.onnx_problem() is None, gan.onnx_problem()
    meta = json.loads(gan.onnx_manifest(gan.DEFAULT_EDGES).read_text())
    assert sorted(meta["graphs"]) == sorted("+".join(g) for g in GRAPHS)
    assert max(meta["max_logit_difference"].values()) < 1e-3


@pytest.mark.parametrize("want", [("boundary",), ("lines",), ("boundary", "tone"), ("boundary", "lines", "tone"),
                                  ("tone",)])
def test_onnx_maps_equal_the_torch_maps(photo, want):
    onnx = gan.OnnxEdgeDetector()
    ref = gan.predict_heads(gan.cached_edge_detector().net, photo, want=want)
    got = onnx.heads(photo, want=want)
    assert sorted(got) == sorted(ref)
    for k in ref:
        assert got[k].shape == photo.shape[:2] and got[k].dtype == np.float32
        assert np.abs(got[k] - ref[k]).max() < 1e-4, k


def test_onnx_multiscale_and_tiles_equal_torch(photo):
    onnx = gan.OnnxEdgeDetector()
    net = gan.cached_edge_detector().net
    ref = gan.predict_heads(net, photo, scales=(0.5, 1.0), want=("boundary",))["boundary"]
    assert np.abs(onnx.heads(photo, scales=(0.5, 1.0), want=("boundary",))["boundary"] - ref).max() < 1e-4
    from gan.edges.heads import heads_of

    tiled = heads_of(onnx._run, photo, want=("boundary",), tile=64, margin=160)["boundary"]
    whole = onnx.heads(photo, want=("boundary",))["boundary"]
    assert np.abs(tiled - whole).max() < 1e-4


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A small outline checkpoint (boundary and tone heads) with its ONNX export."""
    torch.manual_seed(0)
    net = gan.PiDiNet(width=4, dil=4)
    net.add_tone_head(4)
    pt = gan.save_edges(tmp_path_factory.mktemp("small") / "small.pt", net)
    return pt, gan.export_onnx(pt)


def test_export_of_a_small_network_round_trips(small, photo):
    pt, man = small
    meta = json.loads(man.read_text())
    assert meta["heads"] == ["boundary", "tone"] and sorted(meta["graphs"]) == ["boundary", "boundary+tone"]
    det = gan.OnnxEdgeDetector(pt)
    assert det.has_tone and not det.has_lines
    ref = gan.EdgeDetector(pt).heads(photo, want=("boundary", "tone"))
    got = det.heads(photo, want=("boundary", "lines", "tone"))  # a head it lacks is left out
    assert sorted(got) == ["boundary", "tone"]
    for k in ref:
        assert np.abs(got[k] - ref[k]).max() < 1e-4


def test_a_stale_export_is_not_used(small, tmp_path):
    src, _ = small
    pt = tmp_path / src.name
    for f in src.parent.iterdir():
        shutil.copy(f, tmp_path / f.name)
    assert gan.onnx_problem(pt) is None and gan.backend_of("auto", pt) == "onnx"
    net, _ = gan.load_edges(pt, fold=False)
    with torch.no_grad():
        net.fuse.bias += 0.5  # another checkpoint at the same path
    gan.save_edges(pt, net)
    assert "another checkpoint" in gan.onnx_problem(pt)
    assert gan.backend_of("auto", pt) == "torch"
    with pytest.raises(ValueError, match="another checkpoint"):
        gan.backend_of("onnx", pt)
    gan.export_onnx(pt)
    assert gan.onnx_problem(pt) is None
    graph_file(pt, ("boundary",)).write_bytes(b"not a graph")
    assert "changed since the export" in gan.onnx_problem(pt)
    assert gan.backend_of("auto", pt) == "torch"


def test_backend_names_are_checked():
    with pytest.raises(ValueError, match="backend must be one of"):
        gan.backend_of("tensorflow")
    with pytest.raises(ValueError, match="no ONNX export"):
        gan.OnnxEdgeDetector(__file__)


def test_the_learned_style_draws_the_same_on_both_runtimes(photo, monkeypatch):
    import sketchify

    monkeypatch.setenv("SKETCHIFY_BACKEND", "onnx")
    a = sketchify.sketch(photo, style="learned-pencil").ink
    monkeypatch.setenv("SKETCHIFY_BACKEND", "torch")
    b = sketchify.sketch(photo, style="learned-pencil").ink
    assert np.abs(a - b).max() < 1e-3


def test_the_learned_style_runs_without_torch(tmp_path):
    code = ("import sys; sys.modules['torch'] = None; import numpy as np, sketchify; "
            "im = np.full((48, 64, 3), 0.8, np.float32); im[10:30, 12:40] = 0.2; "
            "print(sketchify.default_style(), float(sketchify.sketch(im).ink.max() > 0.5), 'torch' in sys.modules "
            "and sys.modules['torch'] is not None)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["learned", "1.0", "False"], r.stdout
