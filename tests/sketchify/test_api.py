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


# --- parameter and input validation (checked before any work) ---------------------------------

import re  # noqa: E402


@pytest.mark.parametrize("name", list(sketchify.STYLES))
def test_every_style_parameter_has_a_documented_range(name):
    st = sketchify.STYLES[name]
    assert set(st.params) <= set(st.ranges)
    for k, v in st.params.items():  # the defaults pass their own ranges
        st.check({k: v})
    lines = st.describe_params()
    assert len(lines) == len(st.params) and all("=" in ln for ln in lines)
    assert st.name in sketchify._styles.__doc__


@pytest.mark.parametrize("style, key, value, message", [
    ("ink", "sigma_c", 1e6, "sigma_c must be in (0, 64], got 1000000.0"),
    ("ink", "sigma_m", 1e6, "sigma_m must be in [0, 64], got 1000000.0"),
    ("ink", "pre_sigma", 1e6, "pre_sigma must be in [0, 64], got 1000000.0"),
    ("contour", "sigma_c", "thick", "sigma_c must be a finite number in (0, 64], got 'thick'"),
    ("ink", "etf_radius", 5.5, "etf_radius must be an integer in [1, 64], got 5.5"),
    ("ink", "threshold", "fuzzy", "threshold must be one of 'soft', 'hard', 'none', got 'fuzzy'"),
    ("ink", "tau", None, "tau must be a finite number in [0, 1], got None"),
    ("xdog", "sigma", 1e6, "sigma must be in (0, 64], got 1000000.0"),
    ("xdog", "phi", [1, 2], "phi must be a finite number in (0, 10000], got [1, 2]"),
    ("pencil", "rng", 99999999999999999999999, "rng must be an integer in [0, 2**63 - 1]"),
    ("pencil", "weights", "abc", "weights must be 3 finite numbers"),
    ("pencil", "line_width", True, "line_width must be a finite number in (0, 16], got True"),
    ("pencil", "directions", 8, "unknown parameter(s) 'directions' for style 'pencil'"),
    ("shaded", "tone_levels", 1, "tone_levels must be 0"),
    ("shaded", "tone_weight", 2.0, "tone_weight must be in [0, 1], got 2.0"),
    ("learned", "gap", 1e6, "gap must be in [0, 64], got 1000000.0"),
    ("learned", "line_width", 100, "line_width must be in [0, 8], got 100"),
    ("learned", "model", 5, "model must be None"),
    ("learned", "line_low", 0.9, "line_low < line_high"),
])
def test_bad_overrides_are_refused_naming_the_parameter(style, key, value, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        sketchify.STYLES[style].check({key: value})
    # and through the API, before the image is looked at (here: not even a valid image)
    with pytest.raises(ValueError, match=re.escape(message)):
        sketchify.sketch(np.full((4, 4), np.nan, np.float32), style=style, **{key: value})


def test_huge_sigma_fails_fast_on_a_small_photo(photo):
    # used to hang > 120 s: the kernel 2 ceil(3 sigma) + 1 had no bound
    for style, key in [("ink", "sigma_c"), ("ink", "sigma_m"), ("ink", "pre_sigma"), ("xdog", "sigma")]:
        with pytest.raises(ValueError, match=re.escape(f"{key} must be in")):
            sketchify.sketch(photo[:64, :80], style=style, **{key: 1e6})


@pytest.mark.parametrize("image, exc, message", [
    (np.full((8, 8, 3), np.nan, np.float32), ValueError, "image contains NaN"),
    (np.full((8, 8), np.inf, np.float32), ValueError, "image contains NaN or infinite"),
    (np.full((8, 8), 2.0, np.float32), ValueError, "image values must lie in [0, 1]"),
    (np.zeros((8, 8, 2), np.float32), ValueError, "image must have shape"),
    (np.zeros((0, 8), np.float32), ValueError, "image must not be empty"),
    (np.zeros((2, 8, 8, 3), np.float32), ValueError, "image must have shape"),
    (np.zeros((8, 8), np.int32), TypeError, "image array must be float"),
    ([[0.0, 1.0]], TypeError, "image must be a path or a numpy array"),
])
def test_bad_images_are_refused_naming_image(image, exc, message):
    with pytest.raises(exc, match=re.escape(message)):
        sketchify.sketch(image)
    with pytest.raises(exc, match=re.escape(message)):
        sketchify.paint(image, strokes=4, size=16, steps=1)


def test_max_side_is_checked(photo):
    for bad in (0, -3, 2.5, "64"):
        with pytest.raises(ValueError, match="max_side"):
            sketchify.sketch(photo, max_side=bad)


@pytest.mark.parametrize("kw, name", [
    (dict(seed=99999999999999999999999), "seed"), (dict(seed=-1), "seed"), (dict(seed=1.5), "seed"),
    (dict(strokes=0), "strokes"), (dict(strokes=10**6), "strokes"), (dict(strokes=2.5), "strokes"),
    (dict(steps=-1), "steps"), (dict(steps=10**9), "steps"), (dict(size=10**6), "size"),
    (dict(lr=float("nan")), "lr"), (dict(lr=0), "lr"), (dict(style="cubist"), "style"),
    (dict(perceptual="lpips"), "perceptual"), (dict(backend="cuda"), "backend"),
    (dict(finetune_steps=10**9), "finetune_steps"), (dict(relocate_every=-1), "relocate_every"),
    (dict(painter=3), "painter"), (dict(progress="yes"), "progress"),
    (dict(painter_colours="lstsq"), "painter_colours"),
])
def test_paint_arguments_are_checked_first(kw, name):
    # the photo is NaN too: the argument check comes before anything else
    with pytest.raises(ValueError, match=re.escape(name)):
        sketchify.paint(np.full((8, 8, 3), np.nan, np.float32), **kw)


def test_paint_seed_bounds_and_generator(photo):
    small = photo[:24, :32]
    a = sketchify.paint(small, strokes=4, size=16, steps=2, seed=2**63 - 1)
    b = sketchify.paint(small, strokes=4, size=16, steps=2, seed=np.random.default_rng(5))
    c = sketchify.paint(small, strokes=4, size=16, steps=2, seed=np.random.default_rng(5))
    assert len(a.strokes) == 4
    np.testing.assert_array_equal(b.strokes.control, c.strokes.control)


def test_paint_output_size_is_bounded(tmp_path, photo):
    p = sketchify.paint(photo[:24, :32], strokes=4, size=16, steps=1)
    for w in (100_000_000, 0, 20000, 2.5):
        with pytest.raises(ValueError, match="width"):
            sketchify.save_painting(tmp_path / "x.png", p, width=w)
        with pytest.raises(ValueError, match="width"):
            p.render(w)
    with pytest.raises(ValueError, match=re.escape("at most 16777216 px")):
        p.render(6000)  # 6000 x 4500 > 2**24 px, though each side is below 16384
    with pytest.raises(ValueError, match="width"):
        p.svg(100_000_000)
    assert not (tmp_path / "x.png").exists()
