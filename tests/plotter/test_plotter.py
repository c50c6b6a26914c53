"""Plotter output as a user gets it: tone styles as hatching layers, the CLI pen and layer options."""

import subprocess
import sys

import numpy as np
import pytest

import sketchify
import vectorize


@pytest.fixture(scope="module")
def photo():
    """A small synthetic photo: a dark disc, a mid-grey square and a light background."""
    yy, xx = np.mgrid[0:96, 0:128]
    img = np.full((96, 128), 0.9, np.float32)
    img[20:76, 70:120] = 0.5
    img[(yy - 48) ** 2 + (xx - 35) ** 2 < 22 ** 2] = 0.15
    return np.repeat(img[..., None], 3, 2)


@pytest.mark.parametrize("style", ["shaded", "pencil", "xdog"])
def test_tone_styles_hatch(photo, style):
    s, ink = sketchify.vectorize(photo, style=style)
    assert ink.shape == (96, 128) and s.meta["style"] == style
    hatching = s.layer == 3
    assert hatching.sum() > 10 and s.meta["hatching_strokes"] == hatching.sum()
    svg, rep = vectorize.to_svg(s, 128, 96, paper="a5")
    assert "hatching" in rep["layers"] and rep["wide_paths"] == 0
    # darker photo regions get denser hatching: the disc more than the light background
    mid = s.control[hatching, 1]
    disc = ((mid[:, 0] - 35) ** 2 + (mid[:, 1] - 48) ** 2 < 15 ** 2).sum()
    light = ((mid[:, 0] < 60) & (mid[:, 1] > 80)).sum()
    assert disc > light
    off, _ = sketchify.vectorize(photo, style=style, hatching="off")
    assert set(off.layer) <= {0}


def test_white_photo_gives_no_hatching():
    white = np.ones((64, 64, 3), np.float32)
    for style in ("shaded", "pencil", "xdog"):
        s, _ = sketchify.vectorize(white, style=style)
        assert not (s.layer == 3).any()
    with pytest.raises(ValueError, match="hatching"):
        sketchify.vectorize(white, style="ink", hatching="yes")


def test_line_style_unchanged_by_default(photo):
    a, ink = sketchify.vectorize(photo, style="ink")
    b = vectorize.vectorize_ink(sketchify.sketch(photo, style="ink").ink)
    assert np.array_equal(a.control, b.control) and not (a.layer == 3).any()


def run(*args):
    return subprocess.run([sys.executable, "-m", "sketchify", *args], capture_output=True, text=True, timeout=120)


def test_cli_pen_width_layers_and_byte_stable(tmp_path, photo):
    src = tmp_path / "p.png"
    sketchify.save_image(src, photo)
    outs = []
    for k in range(2):
        out = tmp_path / f"o{k}.svg"
        r = run(str(src), "-o", str(out), "-s", "shaded", "--paper", "a4", "--pen-width", "0.5",
                "--layers", "outlines,hatching", "-q")
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    text = outs[0].decode()
    assert 'inkscape:label="outlines"' in text and 'inkscape:label="hatching"' in text
    assert 'inkscape:label="detail"' not in text and 'data-pen-width-mm="0.5"' in text
    r = run(str(src), "-o", str(tmp_path / "x.svg"), "--paper", "a4", "--pen-width", "0.5", "--stroke-width", "2")
    assert r.returncode == 2 and "not both" in r.stderr
    r = run(str(src), "-o", str(tmp_path / "x.svg"), "--layers", "shading")
    assert r.returncode == 2 and "--layers" in r.stderr
