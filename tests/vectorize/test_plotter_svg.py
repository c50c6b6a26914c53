"""Plotter-grade SVG: pen widths in mm, Inkscape layers, byte-stable output."""

import re

import numpy as np
import pytest

import vectorize
from vectorize import StrokeSet, read_svg, to_svg


def _strokes():
    """Two long outline chains, three short ones and two hatching strokes, in a 100 x 80 image."""
    ctrl, group, layer = [], [], []
    for g, (y, n) in enumerate([(10, 4), (30, 4)]):  # long chains: 4 segments of 20 px
        for i in range(n):
            ctrl.append([[10 + 20 * i, y], [20 + 20 * i, y + 2], [30 + 20 * i, y]])
            group.append(g)
            layer.append(0)
    for g in range(3):  # short: 3 px
        ctrl.append([[10 + 10 * g, 60], [11.5 + 10 * g, 61], [13 + 10 * g, 60]])
        group.append(10 + g)
        layer.append(0)
    for g in range(2):
        ctrl.append([[5, 70 + 3 * g], [50, 70 + 3 * g], [95, 70 + 3 * g]])
        group.append(20 + g)
        layer.append(3)
    return StrokeSet(np.array(ctrl, np.float32), np.full((len(ctrl), 2), 1.5, np.float32), group=np.array(group),
                     layer=np.array(layer))


def _layers(svg):
    return re.findall(r'<g inkscape:groupmode="layer" inkscape:label="([^"]+)" id="layer(\d+)"', svg)


def test_pen_width_in_mm_on_a4():
    s = _strokes()
    svg, rep = to_svg(s, 100, 80, paper="a4")
    assert rep["pen_width_mm"] == vectorize.DEFAULT_PEN_WIDTH_MM == 0.3
    scale = float(re.search(r"scale\(([\d.]+)\)", svg).group(1))  # mm per source px
    widths = {float(w) for w in re.findall(r'stroke-width="([\d.]+)"', svg)}
    assert len(widths) == 1 and abs(widths.pop() * scale - 0.3) < 1e-3
    assert 'width="297mm" height="210mm"' in svg and "units: mm" in svg and 'data-pen-width-mm="0.3"' in svg
    svg2, rep2 = to_svg(s, 100, 80, paper="a4", pen_width_mm=0.7)
    w2 = float(re.search(r'stroke-width="([\d.]+)"', svg2).group(1))
    assert abs(w2 * scale - 0.7) < 1e-3
    # variable: each chain's own width (2 * radius = 3 px), as for screen art
    svg3, rep3 = to_svg(s, 100, 80, paper="a4", width_mode="variable")
    assert set(re.findall(r'stroke-width="([\d.]+)"', svg3)) == {"3"} and rep3["pen_width_mm"] is None
    with pytest.raises(ValueError, match="width_mode"):
        to_svg(s, 100, 80, paper="a4", width_mode="fat")
    with pytest.raises(ValueError, match="pen_width_mm"):
        to_svg(s, 100, 80, paper="a4", pen_width_mm=-1)
    with pytest.raises(ValueError, match="not both"):
        to_svg(s, 100, 80, paper="a4", width_mode="pen", stroke_width=2.0)


def test_layers_inkscape_attributes_and_choice():
    s = _strokes()
    svg, rep = to_svg(s, 100, 80, paper="a4", detail_length=10, ink="preview")
    # the hatching is written first: the feature lines lie above it and are plotted after it
    assert _layers(svg) == [("hatching", "3"), ("outlines", "1"), ("detail", "2")]
    assert rep["layers"] == ["outlines", "detail", "hatching"]
    for k, col in vectorize.LAYER_COLORS.items():  # a preview colour per layer
        block = svg.split(f'id="layer{k}"')[1].split("</g>\n</g>")[0]
        assert set(re.findall(r'stroke="(#[0-9a-f]{6})"', block)) == {col}
    # by default (and with ink="black") a pen drawing is black, as the pen plots it
    for kw in ({}, {"ink": "black"}):
        black, _ = to_svg(s, 100, 80, paper="a4", detail_length=10, **kw)
        assert set(re.findall(r'stroke="(#[0-9a-f]{6})"', black)) == {"#000000"}
        assert black.replace("#000000", "") != svg.replace("#000000", "")  # the colours moved
    colored = StrokeSet(s.control, s.radius, color=np.tile([0.8, 0.2, 0.1], (len(s), 1)), group=s.group)
    own, _ = to_svg(colored, 100, 80)  # variable mode keeps a chain's own colour (paintings)
    assert set(re.findall(r'stroke="(#[0-9a-f]{6})"', own)) == {"#cc331a"}
    forced, _ = to_svg(colored, 100, 80, ink="black")
    assert set(re.findall(r'stroke="(#[0-9a-f]{6})"', forced)) == {"#000000"}
    with pytest.raises(ValueError, match="ink"):
        to_svg(s, 100, 80, ink="red")
    counts = {k: svg.split(f'id="layer{k}"')[1].split("</g>\n</g>")[0].count("<path") for k in (1, 2, 3)}
    assert counts == {1: 2, 2: 3, 3: 2}
    only, rep = to_svg(s, 100, 80, paper="a4", layers="outlines,hatching", detail_length=10)
    assert [k for _, k in _layers(only)] == ["3", "1"] and rep["paths"] == 4
    one, _ = to_svg(s, 100, 80, paper="a4", layers="one")
    assert _layers(one) == [("layer 0", "0")]
    screen, _ = to_svg(s, 100, 80)  # no paper: one layer, as before
    assert _layers(screen) == [("layer 0", "0")]
    with pytest.raises(ValueError, match="layers"):
        to_svg(s, 100, 80, paper="a4", layers="outlines,shading")
    # the reader finds the source pixels again in every layer
    back, info = read_svg(svg)
    assert info == {"width": 100, "height": 80} and len(back) == len(s)
    np.testing.assert_allclose(np.sort(back.control.ravel()), np.sort(s.control.ravel()), atol=0.01)


def test_byte_stable_and_warns_about_blobs():
    s = _strokes()
    a = to_svg(s, 100, 80, paper="a4")[0]
    assert a == to_svg(StrokeSet.concat([s]), 100, 80, paper="a4")[0]
    assert a.encode() == to_svg(_strokes(), 100, 80, paper="a4")[0].encode()
    vectorize._svg_write._WARNED.discard("style 'xdog'")
    fat = StrokeSet(s.control, np.full((len(s), 2), 6.0, np.float32), group=s.group, layer=s.layer, meta={"style": "xdog"})
    with pytest.warns(UserWarning, match=r"xdog': 5 of \d+ paths are filled areas up to .* mm wide; "
                                         r"the 0.3 mm pen .*--width-mode variable.*--pen-width"):
        _, rep = to_svg(fat, 100, 80, paper="a4")
    assert rep["wide_paths"] == 5  # outlines and detail; hatching is drawn with the pen anyway
    # one stray blob among many thin paths is counted but not worth a note
    vectorize._svg_write._WARNED.discard("style 'xdog'")
    many = StrokeSet.concat([fat.subset(np.arange(4))] + [s] * 60)  # one fat chain, 420 thin
    many.meta["style"] = "xdog"
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, rep = to_svg(many, 100, 80, paper="a4")
    assert rep["wide_paths"] >= 1


def test_vpype_reads_layers_and_pen_width(tmp_path):
    vp = pytest.importorskip("vpype")
    p = tmp_path / "a.svg"
    vectorize.write_svg(p, _strokes(), 100, 80, paper="a4", detail_length=10)
    doc = vp.read_multilayer_svg(str(p), quantization=0.5)
    assert sorted(doc.layers) == [1, 2, 3]
    assert [doc.layers[k].property("vp_name") for k in (1, 2, 3)] == ["outlines", "detail", "hatching"]
    mm = vp.convert_length("1mm")
    assert doc.page_size == pytest.approx((297 * mm, 210 * mm), rel=1e-4)
    assert doc.layers[1].property("vp_pen_width") == pytest.approx(0.3 * mm, rel=2e-3)
