"""vpype interop: vpype reads every style's SVG; strokes as a LineCollection; `vpype sketchify`."""

import numpy as np
import pytest

import sketchify
import vectorize
from sketchify._vector import HATCH_STYLES

vp = pytest.importorskip("vpype")


def _photo():
    yy, xx = np.mgrid[0:64, 0:80]
    img = np.full((64, 80), 0.85, np.float32)
    img[12:50, 44:74] = 0.45
    img[(yy - 32) ** 2 + (xx - 22) ** 2 < 14 ** 2] = 0.15
    return np.repeat(img[..., None], 3, 2)


def _styles():
    try:
        import torch  # noqa: F401
        return list(sketchify.STYLES)
    except ImportError:
        return [s for s in sketchify.STYLES if not s.startswith("learned")]


@pytest.mark.parametrize("style", _styles())
def test_vpype_reads_every_style(tmp_path, style):
    s, ink = sketchify.vectorize(_photo(), style=style)
    p = tmp_path / f"{style}.svg"
    rep = sketchify.save_svg(p, s, ink.shape[1], ink.shape[0], paper="a4")
    doc = vp.read_multilayer_svg(str(p), quantization=0.5)
    expected = {name: k for k, name in vectorize.LAYER_NAMES.items()}
    assert sorted(doc.layers) == sorted(expected[n] for n in rep["layers"])
    assert [doc.layers[k].property("vp_name") for k in sorted(doc.layers)] == rep["layers"]
    if style in HATCH_STYLES:
        assert "hatching" in rep["layers"]
    mm = vp.convert_length("mm")
    assert doc.page_size == pytest.approx((297 * mm, 210 * mm), rel=1e-4)  # landscape photo, landscape A4
    assert sum(len(l) for l in doc.layers.values()) == rep["paths"]


def test_line_collection_and_document():
    s, ink = sketchify.vectorize(_photo(), style="shaded")
    lc = vectorize.to_line_collection(s)
    assert isinstance(lc, vp.LineCollection) and len(lc) == s.n_chains
    first = s.chains()[0]
    assert lc[0][0] == pytest.approx(complex(*s.control[first[0], 0]), abs=1e-4)
    assert lc[0][-1] == pytest.approx(complex(*s.control[first[-1], 2]), abs=1e-4)
    doc = vectorize.to_vpype_document(s, ink.shape[1], ink.shape[0])
    assert doc.page_size == (80.0, 64.0) and 3 in doc.layers
    assert doc.layers[3].property("vp_name") == "hatching"


def test_plugin_runs_in_a_vpype_pipeline(tmp_path):
    src = tmp_path / "p.png"
    sketchify.save_image(src, _photo())
    out = tmp_path / "out.svg"
    from click.testing import CliRunner
    from vpype_cli import cli

    res = CliRunner().invoke(cli, ["sketchify", "-s", "shaded", str(src), "linesort", "write", str(out)])
    assert res.exit_code == 0, res.output
    doc = vp.read_multilayer_svg(str(out), quantization=0.5)
    assert 1 in doc.layers and 3 in doc.layers
    bad = CliRunner().invoke(cli, ["sketchify", "-s", "nope", str(src)])
    assert bad.exit_code != 0 and "style" in bad.output
