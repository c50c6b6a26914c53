"""The command line's manners (issue "plotter drawings ... and a tool that feels finished"):
black ink by default, preview colours on request, "did you mean", defaults in --help, one plain
note per warning. Run in-process through ``sketchify.cli.main``."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from sketchify.cli import main


@pytest.fixture
def photo_file(tmp_path):
    y, x = np.mgrid[0:64, 0:80]
    img = np.full((64, 80, 3), 230, np.uint8)
    img[(x - 40) ** 2 + (y - 32) ** 2 < 400] = 40  # a dark disc: outlines and tone
    img[10:20, 5:70] = 120
    p = tmp_path / "p.png"
    Image.fromarray(img).save(p)
    return p


def _colours(svg_path):
    return set(re.findall(r'stroke="(#[0-9a-f]{6})"', svg_path.read_text()))


@pytest.mark.parametrize("style", ["ink", "pencil"])
def test_ink_black_by_default_and_preview_on_request(tmp_path, photo_file, style):
    black, preview = tmp_path / "b.svg", tmp_path / "c.svg"
    assert main([str(photo_file), "-o", str(black), "--style", style, "--paper", "a6", "-q"]) == 0
    assert _colours(black) == {"#000000"}
    assert main([str(photo_file), "-o", str(black), "--style", style, "--paper", "a6", "--ink", "black",
                 "-q"]) == 0
    assert _colours(black) == {"#000000"}
    assert main([str(photo_file), "-o", str(preview), "--style", style, "--paper", "a6", "--ink", "preview",
                 "-q"]) == 0
    import vectorize

    assert _colours(preview) <= set(vectorize.LAYER_COLORS.values())
    if style == "pencil":  # its tone is hatching: the hatching layer's preview colour shows
        assert vectorize.LAYER_COLORS[3] in _colours(preview)


def test_did_you_mean(tmp_path, photo_file, capsys):
    out = str(tmp_path / "o.png")
    assert main([str(photo_file), "-o", out, "--style", "inc"]) == 2
    assert "did you mean 'ink'?" in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main([str(photo_file), "-o", out, "--stlye", "ink"])
    assert e.value.code == 2 and "--stlye: did you mean '--style'?" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["paint", str(photo_file), "-o", out, "--brush", "mediun"])
    assert "did you mean 'medium'?" in capsys.readouterr().err
    assert main([str(photo_file), "-o", out, "--style", "ink", "--set", "sigma_cc=1"]) == 2
    assert "did you mean 'sigma_c'?" in capsys.readouterr().err
    assert main([str(photo_file), "-o", out, "--style", "zzzz"]) == 2
    assert "did you mean" not in capsys.readouterr().err  # nothing close: no guess


def test_help_shows_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["paint", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag, default in (("--strokes", "300"), ("--size", "128"), ("--steps", "300")):
        assert re.search(re.escape(flag) + r" \w+ .*?default:? " + default, text), flag
    pytest.importorskip("evaluation")
    from evaluation.compare import METHODS, build_parser

    help_text = " ".join(build_parser().format_help().split())
    assert all(m in help_text for m in METHODS) and "see the report" not in help_text


@pytest.mark.parametrize("flags", [["--tone", "stipple"], ["--tone", "single-line"], ["--hatch-direction", "flow"]])
def test_tone_as_stipples_one_line_or_streamlines(tmp_path, photo_file, flags):
    import sketchify

    out = tmp_path / "t.svg"
    assert main([str(photo_file), "-o", str(out), "--style", "pencil", "--paper", "a6", "-q", *flags]) == 0
    text = out.read_text()
    assert 'inkscape:label="hatching"' in text and text.split('id="layer3"')[1].count("<path") > 0
    key = {"--tone": "tone_as", "--hatch-direction": "hatch_direction"}[flags[0]]
    strokes, _ = sketchify.vectorize(sketchify.load_image(photo_file), style="pencil", **{key: flags[1]})
    tone = strokes.subset(np.nonzero(strokes.layer == 3)[0])
    assert 0 < len(tone) < len(strokes)  # the tone layer beside the outlines
    chains = tone.chains()
    if flags[1] == "single-line":
        assert len(chains) == 1 and len(chains[0]) == len(tone)  # one pen-down path
    elif flags[1] == "stipple":
        assert len(chains) == len(tone) and float(tone.lengths().max()) < 2.0  # dots
    else:
        lengths = [float(tone.lengths()[c].sum()) for c in chains]
        assert min(lengths) >= 6.0 - 0.5 and np.median([len(c) for c in chains]) > 1  # curves, no ticks
