import numpy as np
import pytest

import sketchify


@pytest.mark.parametrize("style", list(sketchify.STYLES))
def test_every_style(style, photo):
    res = sketchify.sketch(photo, style=style)
    assert res.ink.shape == photo.shape[:2] and res.rendered.dtype == np.float32
    np.testing.assert_allclose(res.rendered, 1 - res.ink)
    assert 0 <= res.ink.min() and res.ink.max() <= 1
    assert res.style == style
    # every style puts ink on the dark square and leaves most of the paper white
    assert res.ink[20:60, 20:60].mean() > res.ink[70:, :15].mean()
    assert np.mean(res.ink < 0.5) > 0.4


def test_required_presets_present():
    assert {"ink", "pencil", "contour", "xdog"} <= set(sketchify.STYLES)
    for s in sketchify.STYLES.values():
        assert s.description and s.params


def test_overrides_change_output(photo):
    a = sketchify.sketch(photo, style="xdog")
    b = sketchify.sketch(photo, style="xdog", epsilon=0.9)
    assert b.params["epsilon"] == 0.9 and b.ink.mean() > a.ink.mean()


def test_unknown_style_and_param(photo):
    with pytest.raises(ValueError, match="style must be one of"):
        sketchify.sketch(photo, style="watercolour")
    with pytest.raises(ValueError, match="unknown parameter.*'sigmaa'"):
        sketchify.sketch(photo, style="xdog", sigmaa=2)
    with pytest.raises(ValueError):
        sketchify.sketch(photo, style="ink", sigma_c=-1)


def test_path_input_and_max_side(tmp_path, photo):
    p = sketchify.save_image(tmp_path / "p.png", photo)
    res = sketchify.sketch(p, style="contour", max_side=64)
    assert max(res.ink.shape) == 64


def test_rejects_uint8(photo):
    with pytest.raises(TypeError, match="float"):
        sketchify.sketch((photo * 255).astype(np.uint8))


def test_unpacking(photo):
    ink, rendered, *_ = sketchify.sketch(photo)
    assert ink.shape == rendered.shape
