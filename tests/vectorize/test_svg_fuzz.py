"""Fuzzing read_svg: any input gives a valid stroke set or SVGReadError, never another exception."""

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from vectorize import StrokeSet, SVGReadError, read_svg, to_svg  # noqa: E402

FUZZ = settings(max_examples=300, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow])


def _valid_svg() -> bytes:
    rng = np.random.default_rng(0)
    n = 8
    ctrl = np.round(rng.uniform(0, 60, (n, 3, 2)), 2)
    ctrl[1::2, 0] = ctrl[0::2, 2]
    s = StrokeSet(ctrl, rng.uniform(0.5, 2, (n, 2)), rng.uniform(0.5, 1, (n, 2)), rng.uniform(0, 1, (n, 3)),
                  np.arange(n) // 2)
    return to_svg(s, 64, 48, layers=np.arange(n) % 2, paper="a6")[0].encode()


VALID = _valid_svg()
# pieces that make mutations reach the path, number, transform and entity code
TOKENS = [b"<", b">", b"/>", b'"', b"=", b" ", b",", b"-", b".", b"e", b"e999", b"nan", b"inf", b"0", b"1",
          b"M", b"m", b"Q", b"q", b"C", b"c", b"A", b"a", b"S", b"T", b"H", b"V", b"Z", b"L", b"l",
          b"&amp;", b"&x;", b"<!ENTITY x 'y'>", b"<![CDATA[", b"<g>", b"</g>", b"<path d='M0 0 A 1 1 0 1 1 2 2'/>",
          b' transform="scale(1e308)"', b' transform="rotate(45 1 1) skewX(89.9999)"', b' stroke-width="1e38"',
          b' style="stroke:none"', b'<circle r="1e300"/>', b"\x00", b"\xff", b"\xe2\x82"]


def _check(result):
    strokes, size = result
    assert isinstance(strokes, StrokeSet)
    n = len(strokes)
    assert strokes.control.shape == (n, 3, 2) and strokes.radius.shape == (n, 2)
    assert strokes.opacity.shape == (n, 2) and strokes.color.shape == (n, 3) and strokes.group.shape == (n,)
    for a in (strokes.control, strokes.radius, strokes.opacity, strokes.color):
        assert a.dtype == np.float32 and np.all(np.isfinite(a))
    assert np.all(strokes.radius >= 0)
    assert set(size) == {"width", "height"}


def _read(data):
    try:
        result = read_svg(data)
    except SVGReadError:
        return None
    _check(result)
    return result


def test_valid_svg_reads():
    s, size = read_svg(VALID)
    assert len(s) == 8 and size == {"width": 64, "height": 48}


@FUZZ
@given(st.binary(max_size=400))
def test_random_bytes(data):
    _read(data)


@FUZZ
@given(st.binary(max_size=200))
def test_random_bytes_after_svg_start(tail):
    _read(b'<svg xmlns="http://www.w3.org/2000/svg">' + tail)


@FUZZ
@given(st.integers(0, len(VALID) - 2))
def test_truncations_raise(cut):
    with pytest.raises(SVGReadError):
        read_svg(VALID[:cut])  # every cut loses at least the closing ">" of </svg>


@FUZZ
@given(st.lists(st.tuples(st.integers(0, len(VALID)), st.integers(0, 8), st.sampled_from(TOKENS)),
                min_size=1, max_size=6))
def test_mutations(edits):
    data = bytearray(VALID)
    for pos, delete, token in edits:
        pos = min(pos, len(data))
        data[pos:pos + delete] = token
    _read(bytes(data))


@FUZZ
@given(st.text(alphabet="MmLlHhVvCcSsQqTtAaZz0123456789.,-+eE \n", max_size=60),
       st.sampled_from(["", ' transform="scale(2 0.5) rotate(30)"']))
def test_random_path_data(d, tf):
    _read(f'<svg xmlns="http://www.w3.org/2000/svg"><path d="{d}"{tf}/></svg>')
