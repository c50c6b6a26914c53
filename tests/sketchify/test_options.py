"""The options records of the face (sketchify.TraceOptions, sketchify.PaperOptions)."""

from __future__ import annotations

import numpy as np
import pytest

import sketchify
from sketchify import PaperOptions, TraceOptions


def _photo():
    from skimage import data

    return (data.astronaut()[::8, ::8] / 255.0).astype(np.float32)


def test_the_records_and_the_keyword_form_give_the_same_strokes():
    img = _photo()
    a, _ = sketchify.vectorize(img, style="ink", detail="low", min_length=5, hatching="off")
    b, _ = sketchify.vectorize(img, style="ink", options=TraceOptions(detail="low", min_length=5, hatching="off"))
    assert len(a) == len(b) and np.array_equal(a.control, b.control)


def test_paper_as_a_name_or_a_record():
    img = _photo()
    a, _ = sketchify.vectorize(img, style="pencil", paper="a5", pen_width_mm=0.5)
    b, _ = sketchify.vectorize(img, style="pencil", paper=PaperOptions(paper="a5", pen_width_mm=0.5))
    assert len(a) == len(b)


@pytest.mark.parametrize("kw, words", [
    (dict(detail="ultra"), "detail must be 'low', 'medium' or 'high'"),
    (dict(min_length=-1), "min_length must be a number in [0, 10000]"),
    (dict(tolerance=0), "tolerance must be a number in (0, 100]"),
    (dict(refine_steps=1.5), "refine_steps must be an integer"),
    (dict(hatching="maybe"), "hatching must be 'auto', 'on' or 'off'"),
    (dict(hatch_spacing=0.1), "hatch_spacing must be a number of px in [0.5, 1000]"),
    (dict(hatch_direction="up"), "hatch_direction must be 'fixed' or 'flow'"),
    (dict(lam_len=float("nan")), "lam_len"),
])
def test_trace_options_are_checked_when_made(kw, words):
    with pytest.raises(ValueError) as e:
        TraceOptions(**kw)
    assert words in str(e.value)


@pytest.mark.parametrize("kw, words", [
    (dict(paper="a0"), "paper must be one of"),
    (dict(margin_mm=-1), "margin_mm"),
    (dict(pen_width_mm=0), "pen_width_mm"),
    (dict(width_mode="wobbly"), "width_mode"),
])
def test_paper_options_are_checked_when_made(kw, words):
    with pytest.raises(ValueError, match=words):
        PaperOptions(**kw)


def test_paper_options_give_the_writer_and_the_hatching_their_keywords():
    p = PaperOptions(paper="A4", pen_width_mm=0.5)
    assert p.paper == "a4"
    assert p.svg_kwargs()["width_mode"] == "pen" and p.svg_kwargs()["pen_width_mm"] == 0.5
    assert p.hatch_kwargs() == dict(paper="a4", margin_mm=10.0, pen_width_mm=0.5)
    assert PaperOptions(paper="a4", width_mode="variable").hatch_kwargs() == {}
    assert PaperOptions().hatch_kwargs() == {}


def test_a_setting_given_twice_is_refused():
    img = _photo()
    with pytest.raises(ValueError, match="not both"):
        sketchify.vectorize(img, style="ink", options=TraceOptions(), detail="low")
    with pytest.raises(ValueError, match="not both"):
        sketchify.vectorize(img, style="ink", paper=PaperOptions(paper="a4"), margin_mm=5)
    with pytest.raises(TypeError, match="TraceOptions"):
        sketchify.vectorize(img, style="ink", options={"detail": "low"})


def test_style_min_length_and_tracer_min_length_stay_apart():
    split, rest = TraceOptions.split({"min_length": 3, "sigma_c": 1.2})
    assert split.min_length == 3 and rest == {"sigma_c": 1.2}
