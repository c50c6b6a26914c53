"""read_svg on foreign and corrupt SVG; write_svg refusing non-finite numbers."""

import math

import numpy as np
import pytest

import vectorize
from vectorize import StrokeSet, SVGReadError, read_svg, to_svg, write_svg

NS = 'xmlns="http://www.w3.org/2000/svg"'


def _svg(body, attrs=""):
    return f'<svg {NS} {attrs}>{body}</svg>'


def _quad_points(ctrl, n=400):
    t = np.linspace(0, 1, n)[:, None, None]
    c = np.asarray(ctrl, np.float64)
    return ((1 - t) ** 2 * c[:, 0] + 2 * (1 - t) * t * c[:, 1] + t**2 * c[:, 2]).reshape(-1, 2)


def _max_dist(a, b):
    """Largest distance from a point of ``a`` to the nearest point of ``b`` (both dense samples)."""
    from scipy.spatial import cKDTree

    return float(cKDTree(b).query(a)[0].max())


def _strokes(rng, n=12):
    ctrl = np.round(rng.uniform(0, 150, (n, 3, 2)), 2)
    ctrl[1::2, 0] = ctrl[0::2, 2]  # pairs of strokes form chains
    return StrokeSet(ctrl, np.full((n, 2), 1.25), group=np.arange(n) // 2)


VPYPE = """<?xml version="1.0" encoding="utf-8" ?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:ev="http://www.w3.org/2001/xml-events"
     xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" xmlns:xlink="http://www.w3.org/1999/xlink"
     baseProfile="tiny" height="50mm" version="1.2" viewBox="0 0 200 100" width="100mm">
  <defs/>
  <metadata><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"/></metadata>
  <g fill="none" id="layer1" inkscape:groupmode="layer" inkscape:label="1" stroke="#0000ff"
     stroke-width="2" style="display:inline">
    <path d="M10,10 l5,5 q1,2 3,4 c1 1 2 2 3 3"/>
    <polyline points="0,0 10,0 10,10"/>
  </g>
  <g fill="none" id="layer2" inkscape:groupmode="layer" inkscape:label="2" style="stroke:#ff0000;stroke-width:0.5"
     transform="translate(100 0) scale(2)">
    <line x1="0" y1="0" x2="10" y2="0"/>
    <path d="M0,20 L10,20" stroke-opacity="0.5"/>
  </g>
  <g inkscape:groupmode="layer" id="hidden" style="display:none"><path d="M0 0 L 5 5"/></g>
</svg>
"""


def test_vpype_like_layers_paths_polylines_transforms():
    s, size = read_svg(VPYPE)
    assert size == {"width": 200, "height": 100}  # viewBox user units
    assert s.n_chains == 4 and len(s) == 3 + 2 + 1 + 1
    np.testing.assert_allclose(s.control[0], [[10, 10], [12.5, 12.5], [15, 15]])  # l -> mid control
    np.testing.assert_allclose(s.control[1], [[15, 15], [16, 17], [18, 19]])  # relative q
    np.testing.assert_allclose(s.control[2, [0, 2]], [[18, 19], [21, 22]])  # relative c (a straight cubic)
    np.testing.assert_allclose(s.control[3:5, [0, 2]], [[[0, 0], [10, 0]], [[10, 0], [10, 10]]])
    np.testing.assert_allclose(s.radius[:5], 1.0)  # stroke-width 2 from the layer
    np.testing.assert_allclose(s.color[0], [0, 0, 1])
    # second layer: transform applied, width 0.5 * scale 2, red, opacity from the element
    np.testing.assert_allclose(s.control[5, [0, 2]], [[100, 0], [120, 0]])
    np.testing.assert_allclose(s.control[6, [0, 2]], [[100, 40], [120, 40]])
    np.testing.assert_allclose(s.radius[5:], 0.5)
    np.testing.assert_allclose(s.color[5], [1, 0, 0])
    np.testing.assert_allclose(s.opacity[5:, 0], [1.0, 0.5])
    assert np.all(np.isfinite(s.control)) and s.group.shape == (len(s),)


def test_viewbox_origin_and_units():
    s, size = read_svg(_svg('<path d="M10 20 L 30 40" stroke="#000"/>', 'viewBox="10 20 100 50" width="4in"'))
    assert size == {"width": 100, "height": 50}
    np.testing.assert_allclose(s.control[0, [0, 2]], [[0, 0], [20, 20]])
    s, size = read_svg(_svg('<line x1="0" y1="0" x2="1in" y2="0" stroke-width="1mm"/>', 'width="2in" height="1in"'))
    assert size == {"width": 192, "height": 96}  # no viewBox: CSS px
    np.testing.assert_allclose(s.control[0, 2], [96, 0])
    np.testing.assert_allclose(s.radius[0], 96 / 25.4 / 2, rtol=1e-6)


def test_relative_equals_absolute_and_shorthands():
    rel, _ = read_svg(_svg('<path d="m10 10 l5 5 h5 v-5 c1 1 2 2 3 0 s4 4 5 0 q1 1 2 0 t4 0 z"/>'))
    ab, _ = read_svg(_svg('<path d="M10 10 L15 15 H20 V10 C21 11 22 12 23 10 S27 14 28 10 Q29 11 30 10 T34 10 Z"/>'))
    np.testing.assert_allclose(rel.control, ab.control, atol=1e-5)
    assert rel.n_chains == 1
    np.testing.assert_allclose(ab.control[-2], [[30, 10], [31, 9], [34, 10]])  # T reflects Q's control
    np.testing.assert_allclose(ab.control[-1, 2], [10, 10])  # Z closes
    # implicit line-to after M, several subpaths, compact numbers
    s, _ = read_svg(_svg('<path d="M0,0 10,0 10-10M1.5.5-2e1 3"/>'))
    assert s.n_chains == 2
    np.testing.assert_allclose(s.control[:, 2], [[10, 0], [10, -10], [-20, 3]])
    np.testing.assert_allclose(s.control[2, 0], [1.5, 0.5])


@pytest.mark.parametrize("tol", [0.05, 0.5])
def test_cubics_and_arcs_within_tolerance(tol):
    d = "M10 20 C 60 -40 90 120 140 20 A 40 15 30 1 0 60 80 a 25 25 0 0 1 -30 -30"
    tf = "rotate(17 3 4) scale(1.5 0.7)"
    s, _ = read_svg(_svg(f'<g transform="{tf}"><path d="{d}"/></g>'), tolerance=tol)
    assert np.all(np.diff(s.group) == 0)
    # reference: the exact curves, sampled densely, through the same transform
    t = np.linspace(0, 1, 20001)[:, None]
    P = np.array([[10, 20], [60, -40], [90, 120], [140, 20]], float)
    cub = (1 - t) ** 3 * P[0] + 3 * (1 - t) ** 2 * t * P[1] + 3 * (1 - t) * t**2 * P[2] + t**3 * P[3]
    from vectorize._svg_geometry import _arc_center, _transform  # the centre form is checked by its endpoints below

    arcs = []
    for p0, args, p1 in [((140, 20), (40, 15, 30, 1, 0), (60, 80)), ((60, 80), (25, 25, 0, 0, 1), (30, 50))]:
        _, c, rx, ry, phi, th1, dth, *_ = _arc_center(p0, *args, p1)
        th = th1 + dth * t[:, 0]
        R = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        pts = np.stack([rx * np.cos(th), ry * np.sin(th)], 1) @ R.T + c
        np.testing.assert_allclose(pts[[0, -1]], [p0, p1], atol=1e-9)
        arcs.append(pts)
    M = _transform(tf)
    ref = np.concatenate([cub] + arcs) @ M[:2, :2].T + M[:2, 2]
    ours = _quad_points(s.control, 2000)
    assert _max_dist(ours, ref) < tol + 0.02
    assert _max_dist(ref, ours) < tol + 0.02


def test_shapes_and_default_stroke_width():
    s, _ = read_svg(_svg('<circle cx="50" cy="50" r="20"/><rect x="0" y="0" width="10" height="5"/>'
                         '<ellipse cx="0" cy="0" rx="5" ry="2" stroke="none"/><polygon points="0 0 5 0 5 5"/>'))
    assert s.n_chains == 3  # stroke="none" is not drawn
    circle = _quad_points(s.subset(s.chains()[0]).control)
    np.testing.assert_allclose(np.hypot(*(circle - 50).T), 20, atol=0.05)
    np.testing.assert_allclose(s.radius, 0.5)  # SVG default stroke-width 1 user unit


def test_fill_only_elements_are_not_strokes():
    svg = _svg('<rect width="100%" height="100%" fill="#ffffff"/><path d="M0 0 L5 5 L0 5 z" fill="red"/>'
               '<g fill="none"><path d="M0 0 L 1 1"/></g><path d="M0 0 L 2 2" fill="red" stroke="blue"/>',
               'viewBox="0 0 10 10"')
    s, _ = read_svg(svg)
    assert s.n_chains == 2
    np.testing.assert_allclose(s.color, [[0, 0, 0], [0, 0, 1]])


def test_missing_stroke_width_scales_with_transform():
    s, _ = read_svg(_svg('<g transform="scale(3)"><path d="M0 0 L 1 1"/></g>'))
    np.testing.assert_allclose(s.radius, 1.5)


def test_own_roundtrip_exact(tmp_path):
    s = _strokes(np.random.default_rng(0))
    p = tmp_path / "a.svg"
    write_svg(p, s, 160, 120, order=False)
    back, size = read_svg(p)
    assert size == {"width": 160, "height": 120}
    np.testing.assert_array_equal(back.control, s.control)
    np.testing.assert_array_equal(back.group, s.group)
    np.testing.assert_allclose(back.radius, s.radius)
    # with a paper size the path data stay in source pixels inside the drawing group
    write_svg(p, s, 160, 120, order=False, paper="a4")
    back, size = read_svg(str(p))
    assert size == {"width": 160, "height": 120}
    np.testing.assert_array_equal(back.control, s.control)


def test_valid_svg_without_strokes_is_empty():
    s, size = read_svg(_svg("<title>nothing</title>", 'viewBox="0 0 30 20"'))
    assert len(s) == 0 and size == {"width": 30, "height": 20}
    s, _ = read_svg(_svg('<path d=""/><path d="M5 5"/><path d="M5 5 z"/>'))
    assert len(s) == 0


def test_truncated_half_file_raises(tmp_path):
    s = _strokes(np.random.default_rng(1), 30)
    p = tmp_path / "full.svg"
    write_svg(p, s, 160, 120)
    half = tmp_path / "half.svg"
    half.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    with pytest.raises(SVGReadError, match="half.svg.*truncated"):
        read_svg(half)


@pytest.mark.parametrize("content, reason", [
    (b"", "empty"),
    (b"  \n\t ", "empty"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not XML"),
    (b"hello, this is not an svg", "not XML"),
    (b"<svg " + NS.encode() + b"><path d='M0 0 L1 1'/></svg><junk/>", "well-formed"),
    (b"<html><body/></html>", "root element is <html>"),
    (b'<svg xmlns="http://example.com/other"/>', "not <svg>"),
    (b'<?xml version="1.0" encoding="U-TF-8"?><svg ' + NS.encode() + b"/>", "decode"),
    (b"<svg " + NS.encode() + b"><path d='M0 0 L1 1'/>", "truncated"),
])
def test_garbage_files_raise(tmp_path, content, reason):
    p = tmp_path / "bad.svg"
    p.write_bytes(content)
    with pytest.raises(SVGReadError, match=reason) as e:
        read_svg(p)
    assert "bad.svg" in str(e.value) and e.value.source == str(p)


def test_missing_file():
    with pytest.raises(SVGReadError, match="no such file"):
        read_svg("/nonexistent/dir/x.svg")
    assert issubclass(SVGReadError, ValueError) and vectorize.SVGReadError is SVGReadError


@pytest.mark.parametrize("body, reason", [
    ('<path stroke-width="2"/>', "no d attribute"),
    ('<path d="M0 0 Q1 1"/>', "expected a number"),
    ('<path d="L 3 4"/>', "must begin with M"),
    ('<path d="M0 0 X 3 4"/>', "expected a command"),
    ('<path d="M0 0 L1 1 2"/>', "expected a number"),
    ('<path d="M0 0 L1,"/>', "path data"),
    ('<path d="M0 0 L nan 1"/>', "expected a number"),
    ('<path d="M0 0 L inf 1"/>', "expected a number"),
    ('<path d="M0 0 L 1e999 1"/>', "out of range"),
    ('<path d="M0 0 A 1 1 0 2 0 5 5"/>', "flag"),
    ('<path d="M0 0 L 1 1" stroke-width="inf"/>', "stroke-width"),
    ('<path d="M0 0 L 1 1" stroke-width="-1"/>', "stroke-width"),
    ('<path d="M0 0 L 1 1" style="stroke-width:NaN"/>', "stroke-width"),
    ('<path d="M0 0 L 1 1" transform="scale(1e999)"/>', "transform"),
    ('<path d="M0 0 L 1 1" transform="skew(3)"/>', "transform"),
    ('<g transform="scale(1e300)"><path d="M0 0 L 1e300 1"/></g>', "finite"),
    ('<polyline points="0 0 1"/>', "odd"),
    ('<polyline points="0 0 1 nan"/>', "points"),
    ('<circle r="-1"/>', "negative"),
])
def test_malformed_elements_raise(body, reason):
    with pytest.raises(SVGReadError, match=reason):
        read_svg(_svg(body))


def test_bad_viewbox_raises():
    for vb in ("0 0 0 10", "0 0 10", "0 0 nan 10", "a b c d"):
        with pytest.raises(SVGReadError, match="viewBox"):
            read_svg(_svg("", f'viewBox="{vb}"'))


def test_entity_bomb_and_external_entities_refused():
    bomb = ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa">'
            + "".join(f'<!ENTITY {chr(98 + i)} "{("&" + chr(97 + i) + ";") * 10}">' for i in range(8))
            + f']><svg {NS}><title>&i;</title></svg>')
    with pytest.raises(SVGReadError, match="entit"):
        read_svg(bomb)
    ext = f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]><svg {NS}>&x;</svg>'
    with pytest.raises(SVGReadError, match="entit"):
        read_svg(ext)
    # a plain DOCTYPE (no entities), as older Inkscape and Illustrator write, is fine
    doc = ('<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">'
           + _svg('<path d="M0 0 L1 1"/>'))
    assert len(read_svg(doc)[0]) == 1


@pytest.mark.parametrize("width", [math.inf, -math.inf, math.nan, 0, -1.0, "2"])
def test_write_refuses_bad_stroke_width(tmp_path, width):
    s = _strokes(np.random.default_rng(2))
    p = tmp_path / "out.svg"
    with pytest.raises(ValueError, match="stroke_width"):
        write_svg(p, s, 160, 120, stroke_width=width)
    assert not p.exists() and not list(tmp_path.iterdir())


def test_write_refuses_non_finite_strokes(tmp_path):
    s = _strokes(np.random.default_rng(3))
    s.control[3, 1, 0] = np.nan  # the arrays can be changed after the checks of StrokeSet
    with pytest.raises(ValueError, match="control"):
        write_svg(tmp_path / "a.svg", s, 160, 120)
    s = _strokes(np.random.default_rng(3))
    s.radius[0] = np.inf
    with pytest.raises(ValueError, match="radius"):
        to_svg(s, 160, 120)
    s = _strokes(np.random.default_rng(3))
    s.radius[:2] = 0
    with pytest.raises(ValueError, match="stroke width"):
        to_svg(s, 160, 120, order=False)
    to_svg(s, 160, 120, stroke_width=1.5)  # one width for all is fine
    for size in [(math.inf, 100), (100, 0), (100,)]:
        with pytest.raises(ValueError, match="paper_size_mm"):
            to_svg(_strokes(np.random.default_rng(3)), 160, 120, paper_size_mm=size)
    assert not list(tmp_path.iterdir())


def test_title_is_escaped():
    svg, _ = to_svg(_strokes(np.random.default_rng(4)), 160, 120, title="a <b> & c")
    assert len(read_svg(svg)[0]) == 12
