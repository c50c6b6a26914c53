"""Tone as hatching: vectorize.hatch."""

import numpy as np
import pytest

from vectorize import StrokeSet, hatch, line_thresholds, order_chains, to_svg


def _patch(value, size=80, pad=10):
    t = np.zeros((size, size), np.float32)
    t[pad:size - pad, pad:size - pad] = value
    return t


def _offsets(s, angle):
    """Perpendicular offsets of the strokes' midpoints for a family at ``angle`` degrees."""
    th = np.radians(angle)
    n = np.array([np.sin(th), np.cos(th)])  # normal of (cos, -sin) in y-down coordinates
    return np.unique(np.round(s.control[:, 1] @ n, 3))


@pytest.mark.parametrize("angle", [0.0, 45.0, 90.0, -30.0])
def test_flat_grey_patch_gives_parallel_strokes_with_the_expected_spacing(angle):
    thr = line_thresholds(1)[0]  # one family: thresholds of the four sub-levels
    for value, every in [((thr[0] + thr[1]) / 2, 4), ((thr[1] + thr[2]) / 2, 2), ((thr[3] + 1) / 2, 1)]:
        s = hatch(_patch(value), spacing=2.0, angles=(angle,), min_length=2.0)
        assert len(s) > 5 and set(s.layer) == {3}
        d = s.control[:, 2] - s.control[:, 0]
        cross = d[:, 0] * np.sin(np.radians(-angle)) - d[:, 1] * np.cos(np.radians(-angle))
        assert np.allclose(cross, 0, atol=1e-3)  # every stroke along the family's direction
        assert np.allclose(s.control[:, 1], s.control[:, [0, 2]].mean(1), atol=1e-4)  # straight quadratics
        gaps = np.diff(_offsets(s, angle))
        assert np.allclose(gaps, 2.0 * every, atol=0.01), (value, gaps)
        # clipped to the patch: every end inside it (half a sample step of slack)
        assert s.control.min() >= 10 - 0.6 and s.control.max() <= 70 + 0.6


def test_darker_tones_cross_hatch():
    light = hatch(_patch(0.2), spacing=2.0)
    dark = hatch(_patch(0.95), spacing=2.0)
    def dirs(s):
        d = s.control[:, 2] - s.control[:, 0]
        return set(np.round(np.degrees(np.arctan2(-d[:, 1], d[:, 0])) % 180).astype(int))
    assert dirs(light) == {45}
    assert dirs(dark) == {45, 135, 0, 90}
    assert len(dark) > 4 * len(light)


def test_white_gives_no_hatching_and_bad_input():
    assert len(hatch(np.zeros((50, 60), np.float32))) == 0
    assert len(hatch(np.full((50, 60), 0.04, np.float32))) == 0  # below min_tone
    with pytest.raises(ValueError, match="tone"):
        hatch(np.zeros((4, 4, 3), np.float32))
    with pytest.raises(ValueError, match="spacing"):
        hatch(np.zeros((4, 4), np.float32), spacing=0)
    with pytest.raises(ValueError, match="sublevels"):
        hatch(np.zeros((4, 4), np.float32), sublevels=3)


def test_flow_turns_the_hatching_and_svg_layer():
    t = _patch(0.3, size=96, pad=0)
    flow = np.zeros((96, 96, 2), np.float32)
    flow[:, :48] = [1, 0]  # horizontal tangents on the left
    flow[:, 48:] = [0, 1]  # vertical on the right
    s = hatch(t, spacing=2.0, angles=(0.0,), flow=flow, flow_cell=48)
    d = s.control[:, 2] - s.control[:, 0]
    left = s.control[:, 1, 0] < 48
    assert np.allclose(d[left, 1], 0, atol=1e-3) and np.allclose(d[~left, 0], 0, atol=1e-3)
    ordered, rep = order_chains(s)
    assert rep["travel_after"] < rep["travel_before"] and set(ordered.layer) == {3}
    svg, rep = to_svg(s, 96, 96, paper="a5")
    assert rep["layers"] == ["hatching"] and 'inkscape:label="hatching"' in svg
    assert isinstance(StrokeSet.concat([s, s]).layer, np.ndarray)
