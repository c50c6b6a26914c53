"""The tone's strokes stop at the drawing's outlines (issue "plotter drawings ... an artist
would sign": "hatching clipped to regions, never past an outline")."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import sketchify
import vectorize
from vectorize import bezier


def _disc_outline(n=120, r=40):
    lines = np.zeros((n, n), np.float32)
    cv2.circle(lines, (n // 2, n // 2), r, 1.0, 2)
    return lines


def _points(strokes, k=16):
    t = np.linspace(0, 1, k)
    return np.concatenate([bezier.evaluate(strokes.control, tt) for tt in t]) if len(strokes) else np.zeros((0, 2))


@pytest.mark.parametrize("direction", ["fixed", "flow"])
def test_no_hatching_line_crosses_an_outline(direction):
    n, r = 120, 40
    lines = _disc_outline(n, r)
    tone = np.full((n, n), 0.6, np.float32)
    photo = np.ones((n, n, 3), np.float32)
    photo[lines > 0] = 0.0
    free = sketchify.hatch_tone(tone, photo, spacing=3.0, direction=direction)
    clipped = sketchify.hatch_tone(tone, photo, spacing=3.0, direction=direction, lines=lines)
    assert len(clipped) > 20

    def crossings(strokes):
        count = 0
        for c in strokes.chains():
            p = _points(strokes.subset(c))
            d = np.hypot(p[:, 0] - n / 2, p[:, 1] - n / 2)
            count += bool((d < r - 1.5).any() and (d > r + 1.5).any())
        return count

    assert crossings(free) > 0  # without the outline the hatching runs through it (the test can fail)
    assert crossings(clipped) == 0
    # and nothing is drawn on the outline itself
    p = _points(clipped)
    d = np.hypot(p[:, 0] - n / 2, p[:, 1] - n / 2)
    assert not ((np.abs(d - r) < 0.5).any())


def test_hatch_region_is_checked():
    with pytest.raises(ValueError, match="region"):
        vectorize.hatch(np.full((8, 8), 0.5, np.float32), region=np.ones((4, 4), bool))
    with pytest.raises(ValueError, match="region"):
        vectorize.hatch(np.full((8, 8), 0.5, np.float32), region=np.ones((8, 8), np.uint8))


@pytest.mark.parametrize("direction", ["fixed", "flow"])
def test_no_hatching_line_is_a_tick(direction):
    from sketchify._vector import MIN_HATCH_SPACINGS

    rng = np.random.default_rng(0)
    tone = cv2.GaussianBlur(rng.random((96, 96)).astype(np.float32), (0, 0), 4)
    tone = np.clip((tone - tone.min()) / (tone.max() - tone.min()), 0, 1)  # patchy tone: many short runs
    spacing = 3.0
    strokes = sketchify.hatch_tone(tone, None, spacing=spacing, direction=direction)
    lengths = strokes.lengths()
    per_chain = np.array([lengths[c].sum() for c in strokes.chains()])
    assert len(per_chain) > 10 and per_chain.min() >= MIN_HATCH_SPACINGS * spacing - 0.6
    loose = vectorize.hatch(tone, spacing=spacing, min_length=0.0)  # without the floor: ticks (can fail)
    assert (loose.lengths() < MIN_HATCH_SPACINGS * spacing - 0.6).any()


def test_small_fills_stay_strokes_large_ones_are_hatched():
    from sketchify._vector import MIN_FILL_SPACINGS, _fill_split

    ink = np.zeros((600, 600), np.float32)  # the default hatch spacing: 3 px
    cv2.circle(ink, (50, 50), 4, 1.0, -1)  # a pupil, 9 px across: under 3 spacings squared
    cv2.rectangle(ink, (300, 300), (400, 400), 1.0, -1)  # a big dark area
    cv2.line(ink, (10, 580), (90, 580), 1.0, 1)  # a line
    assert np.count_nonzero(ink[40:61, 40:61]) < (MIN_FILL_SPACINGS * 3.0) ** 2
    lines, tone = _fill_split(ink)
    assert tone[50, 50] == 0 and lines[50, 50] == 1  # the small fill is drawn as a stroke
    assert tone[350, 350] == 1 and lines[350, 350] == 0  # the large one is hatched
    assert tone[580, 50] == 0 and lines[580, 50] == 1


@pytest.mark.parametrize("direction", ["fixed", "flow"])
@pytest.mark.parametrize("spacing", [3.0, 5.0])
def test_hatching_keeps_a_halo_of_one_spacing_around_the_lines(direction, spacing):
    """An illustrator's halo (sketchify._vector.HALO_SPACINGS): no hatching within about one
    densest spacing of a drawn line, so the lines (a face's features) read above the tone;
    the hatching still reaches up to the halo."""
    n, r = 120, 40
    lines = _disc_outline(n, r)  # 2 px thick: the ring's pixels reach r + 1.5 from the centre
    tone = np.full((n, n), 0.8, np.float32)
    photo = np.ones((n, n, 3), np.float32)
    photo[lines > 0] = 0.0
    p = _points(sketchify.hatch_tone(tone, photo, spacing=spacing, direction=direction, lines=lines))
    gap = np.abs(np.hypot(p[:, 0] - n / 2, p[:, 1] - n / 2) - r)
    assert gap.min() >= spacing - 0.5  # 1 px before the halo: this fails
    assert gap.min() <= spacing + 3.0  # ... and the tone comes right up to it
