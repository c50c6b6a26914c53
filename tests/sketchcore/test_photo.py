"""sketchcore.prepare_image: the one image preparation every entry point uses."""

from __future__ import annotations

import numpy as np
import pytest

from sketchcore import MemoryLimitError, prepare_image, save_image


def _rgba():
    img = np.zeros((20, 30, 4), np.float32)  # black where transparent: must become paper
    img[5:15, 10:20] = (0.2, 0.4, 0.6, 1.0)
    return img


def test_an_rgba_array_and_an_rgba_file_are_composited_on_white_alike(tmp_path):
    a = prepare_image(_rgba(), mode="rgb").image
    assert a.shape == (20, 30, 3) and a.dtype == np.float32 and a.flags.c_contiguous
    assert np.all(a[0, 0] == 1.0) and np.allclose(a[10, 15], (0.2, 0.4, 0.6))
    p = tmp_path / "t.png"
    save_image(p, _rgba())
    f, path = prepare_image(p, mode="rgb")
    assert path == p
    np.testing.assert_allclose(f, a, atol=1 / 255)


@pytest.mark.parametrize("mode, shape", [("keep", (20, 30)), ("rgb", (20, 30, 3)), ("gray", (20, 30))])
def test_modes(mode, shape):
    gray = np.full((20, 30), 0.25, np.float32)
    out = prepare_image(gray, mode=mode).image
    assert out.shape == shape and np.allclose(out, 0.25)
    assert prepare_image(_rgba(), mode="gray").image.shape == (20, 30)


def test_max_side_and_bad_arguments():
    assert prepare_image(np.ones((40, 80, 3), np.float32), max_side=20).image.shape == (10, 20, 3)
    with pytest.raises(ValueError, match="max_side"):
        prepare_image(np.ones((4, 4), np.float32), max_side=0)
    with pytest.raises(ValueError, match="mode"):
        prepare_image(np.ones((4, 4), np.float32), mode="cmyk")
    with pytest.raises(TypeError, match="drawing array must be float"):
        prepare_image(np.ones((4, 4), np.uint8), name="drawing")
    with pytest.raises(ValueError, match="photo"):
        prepare_image(np.full((4, 4), 2.0, np.float32), name="photo")


def test_the_stage_memory_is_checked_at_the_working_size(monkeypatch):
    monkeypatch.setenv("SKETCHIFY_MAX_MEMORY", str(512 * 2 ** 20))
    big = np.ones((4000, 4000), np.float32)
    with pytest.raises(MemoryLimitError):
        prepare_image(big, stage="learned")
    assert prepare_image(big, stage="learned", max_side=200).image.shape == (200, 200)


def test_trace_and_paint_composite_an_rgba_array_like_a_file():
    import sketchify

    strokes, ink = sketchify.trace(_rgba())
    assert ink[0, 0] == 0.0  # transparent black is paper, not ink
