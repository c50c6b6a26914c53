"""Every filter parameter has a documented range, checked before any work.

Table-driven: each bad value of each parameter of each filter raises a ValueError that names
the parameter. All cases run on tiny images, so a check that came too late (after a Gaussian
of radius 3e6, say) would show up as a hang rather than a pass; none of them needs more than a
few milliseconds.
"""

import re

import numpy as np
import pytest

import filters
from sketchcore.checks import KERNEL_MAX, SIGMA_MAX, check_range, check_seed, gaussian_ksize
from filters._gauss import gaussian

IMG = np.full((12, 14, 3), 0.6, np.float32)
IMG[3:9, 4:10] = 0.2

FILTERS = {
    "xdog": filters.xdog,
    "dog": filters.dog,
    "fdog": filters.fdog,
    "edge_tangent_flow": filters.edge_tangent_flow,
    "canny": filters.canny,
    "sobel": filters.sobel,
    "tone_map": filters.tone_map,
    "pencil": filters.pencil,
}

HUGE = 1e6
NAN, INF = float("nan"), float("inf")

# (filter, parameter, bad values); the error must name the parameter
BAD = [
    # XDoG / DoG: sigma in (0, 64], k in (1, 10] (k * sigma <= 256), p in [0, 1000]
    ("xdog", "sigma", [HUGE, 65.0, 0.0, -1.0, NAN, INF, "1", True, None]),
    ("xdog", "k", [1.0, 0.5, 11.0, HUGE, NAN, "1.6"]),
    ("xdog", "p", [-1.0, 1e4, NAN, INF]),
    ("xdog", "epsilon", [NAN, INF, -INF, 1e4, "0.5"]),
    ("xdog", "phi", [0.0, -1.0, 1e5, NAN]),
    ("xdog", "threshold", ["medium", "", None, 1, ["soft"]]),
    ("dog", "sigma", [HUGE, 0.0, NAN]),
    ("dog", "k", [1.0, HUGE]),
    ("dog", "p", [-0.5, HUGE]),
    # FDoG: sigma_c in (0, 64], sigma_m and pre_sigma in [0, 64], ...
    ("fdog", "sigma_c", [HUGE, 64.5, 0.0, -1.0, NAN, INF, "1"]),
    ("fdog", "sigma_m", [HUGE, 65.0, -1.0, NAN]),
    ("fdog", "pre_sigma", [HUGE, 65.0, -0.1, NAN, INF]),
    ("fdog", "rho", [-0.1, 1.1, NAN]),
    ("fdog", "tau", [-0.1, 1.5, NAN]),
    ("fdog", "phi", [0.0, HUGE, NAN]),
    ("fdog", "iterations", [0, 11, 1.5, HUGE, "2", True]),
    ("fdog", "etf_radius", [0, 65, 10**9, 2.5]),
    ("fdog", "etf_iterations", [-1, 51, 10**9, 1.0]),
    ("fdog", "etf_sigma", [HUGE, -1.0, NAN]),
    ("fdog", "threshold", ["x", None, 3]),
    ("fdog", "flow", [(np.zeros((3, 3, 2)), None), "flow", (np.full((12, 14, 2), np.nan), None)]),
    ("edge_tangent_flow", "radius", [0, 65, 10**9, 1.5]),
    ("edge_tangent_flow", "iterations", [-1, 51, 10**9]),
    ("edge_tangent_flow", "eta", [0.0, -1.0, 101.0, NAN]),
    ("edge_tangent_flow", "sigma", [HUGE, -1.0, NAN]),
    # Canny / Sobel
    ("canny", "sigma", [HUGE, 0.0, -1.0, NAN, "2"]),
    ("canny", "high_quantile", [0.0, 1.0, 2.0, NAN]),
    ("canny", "low_ratio", [0.0, 1.5, NAN]),
    ("canny", "output", ["soft", None]),
    ("sobel", "sigma", [HUGE, -1.0, NAN, INF]),
    ("sobel", "normalize", ["l2", None, True]),
    # tone map: radius in [1, 64] ([1, 16] bilateral), strength in (0, 1000], ...
    ("tone_map", "smoothing", ["median", None]),
    ("tone_map", "radius", [0, 65, 10**9, 2.0]),
    ("tone_map", "strength", [0.0, -1.0, 1e4, NAN]),
    ("tone_map", "levels", [1, -1, 257, 2.0]),
    ("tone_map", "softness", [-0.1, 1e3, NAN]),
    ("tone_map", "gamma", [0.0, 1e3, NAN, INF]),
    # pencil
    ("pencil", "kernel_fraction", [0.0, 0.9, NAN]),
    ("pencil", "line_width", [0.0, 17.0, HUGE, NAN]),
    ("pencil", "stroke_gamma", [0.0, 11.0, NAN]),
    ("pencil", "directions", [1, 65, 10**9, 8.0]),
    ("pencil", "weights", [(1, -1, 1), (0, 0, 0), (1, 2), "abc", (1, NAN, 1), (1, 1e9, 1)]),
    ("pencil", "texture_lambda", [0.0, -1.0, 1e3, NAN]),
    ("pencil", "texture_angle", [NAN, INF, 1e4]),
    ("pencil", "tone_blur", [HUGE, -1.0, NAN]),
    ("pencil", "rng", [-1, 2**63, 99999999999999999999999, 1.5, "0"]),
    ("pencil", "return_parts", ["yes", 1, None]),
]

CASES = [(f, p, v) for f, p, vals in BAD for v in vals]


def _call(name, **kw):
    img = IMG if name != "fdog" or "flow" not in kw else IMG.mean(-1)
    return FILTERS[name](img, **kw)


@pytest.mark.parametrize("fname, param, value", CASES,
                         ids=[f"{f}-{p}-{v!r}"[:60] for f, p, v in CASES])
def test_bad_parameter_is_refused_naming_it(fname, param, value):
    with pytest.raises(ValueError, match=re.escape(param)):
        _call(fname, **{param: value})


def test_message_names_parameter_range_and_value():
    with pytest.raises(ValueError, match=re.escape("sigma_c must be in (0, 64], got 1000000.0")):
        filters.fdog(IMG, sigma_c=1e6)
    with pytest.raises(ValueError, match=re.escape("sigma must be in (0, 64], got 1000000.0")):
        filters.xdog(IMG, sigma=1e6)
    with pytest.raises(ValueError, match=re.escape("pre_sigma must be in [0, 64], got 1e+20")):
        filters.fdog(IMG, pre_sigma=1e20)
    with pytest.raises(ValueError, match=re.escape("sigma_c must be a finite number in (0, 64], got nan")):
        filters.fdog(IMG, sigma_c=NAN)
    with pytest.raises(ValueError, match=re.escape("etf_radius must be an integer in [1, 64], got 2.5")):
        filters.fdog(IMG, etf_radius=2.5)
    with pytest.raises(ValueError, match=r"threshold must be one of 'soft', 'hard', got 'medium'"):
        filters.xdog(IMG, threshold="medium")


def test_parameters_are_checked_before_the_image():
    # a bad parameter is reported even with a bad image: nothing ran before the check
    for name, kw in [("xdog", dict(sigma=HUGE)), ("fdog", dict(sigma_m=HUGE)), ("canny", dict(sigma=HUGE)),
                     ("sobel", dict(sigma=HUGE)), ("tone_map", dict(gamma=0)), ("pencil", dict(tone_blur=HUGE))]:
        with pytest.raises(ValueError, match=next(iter(kw))):
            FILTERS[name](np.full((4, 4), np.nan, np.float32), **kw)


def test_xdog_outer_scale_is_bounded():
    filters.xdog(IMG, sigma=SIGMA_MAX, k=4.0)  # the largest allowed outer scale, 256 px
    with pytest.raises(ValueError, match=re.escape("k * sigma")):
        filters.xdog(IMG, sigma=SIGMA_MAX, k=4.5)


def test_largest_allowed_values_run_on_a_tiny_image():
    for name, kw in [("xdog", dict(sigma=SIGMA_MAX)), ("fdog", dict(sigma_c=4.0, sigma_m=SIGMA_MAX, pre_sigma=SIGMA_MAX)),
                     ("canny", dict(sigma=SIGMA_MAX)), ("sobel", dict(sigma=SIGMA_MAX)),
                     ("tone_map", dict(radius=64)), ("tone_map", dict(smoothing="bilateral", radius=16)),
                     ("pencil", dict(tone_blur=SIGMA_MAX, kernel_fraction=0.5, directions=64))]:
        out = FILTERS[name](IMG, **kw)
        out = out[0] if isinstance(out, tuple) else out
        assert out.shape == IMG.shape[:2] and np.isfinite(out).all()


def test_canny_thresholds():
    for kw in [dict(low=-1.0, high=0.5), dict(low=0.1, high=NAN), dict(low=0.1, high=1e9), dict(low="a", high=1.0)]:
        bad = "low" if kw["low"] in (-1.0, "a") else "high"
        with pytest.raises(ValueError, match=bad):
            filters.canny(IMG, **kw)


def test_bilateral_radius_is_bounded_tighter():
    filters.tone_map(IMG, radius=40)  # guided: O(1) per pixel at any radius
    with pytest.raises(ValueError, match=re.escape("radius must be in [1, 16], got 40")):
        filters.tone_map(IMG, smoothing="bilateral", radius=40)


@pytest.mark.parametrize("kw, name", [
    (dict(sigma_b=0), "sigma_b"), (dict(sigma_b=NAN), "sigma_b"), (dict(sigma_d=-1), "sigma_d"),
    (dict(u_a=200, u_b=100), "u_a"), (dict(u_b=300), "u_b"), (dict(mu_d=INF), "mu_d"),
    (dict(weights=(1, -1, 1)), "weights"),
])
def test_tone_histogram_bounds(kw, name):
    with pytest.raises(ValueError, match=name):
        filters.pencil_tone_histogram(**kw)


@pytest.mark.parametrize("kw, name", [
    (dict(shape=(0, 4)), "shape"), (dict(shape=(4, 10**9)), "shape"), (dict(shape=(4.5, 4)), "shape"),
    (dict(shape=(8, 8), angle=NAN), "angle"), (dict(shape=(8, 8), length=10**9), "length"),
    (dict(shape=(8, 8), length=2), "length"), (dict(shape=(8, 8), rng=-3), "rng"),
    (dict(shape=(8, 8), darkness=2.0), "darkness"),
])
def test_pencil_texture_bounds(kw, name):
    with pytest.raises(ValueError, match=name):
        filters.pencil_texture(**kw)


@pytest.mark.parametrize("kw, name", [
    (dict(size=10**9), "size"), (dict(size=2), "size"), (dict(size=9, directions=0), "directions"),
    (dict(size=9, width=0), "width"), (dict(size=9, width=1e9), "width"),
])
def test_line_kernel_bounds(kw, name):
    from filters._pencil import line_kernels

    with pytest.raises(ValueError, match=name):
        line_kernels(**kw)


def test_guided_filter_bounds():
    g = IMG.mean(-1)
    for kw, name in [(dict(radius=0), "radius"), (dict(radius=10**9), "radius"), (dict(eps=0), "eps"),
                     (dict(eps=NAN), "eps")]:
        with pytest.raises(ValueError, match=name):
            filters.guided_filter(g, g, **kw)
    with pytest.raises(ValueError, match="guide"):
        filters.guided_filter(g, np.full_like(g, np.nan))


def test_gaussian_kernel_is_bounded():
    assert gaussian_ksize(SIGMA_MAX) == 2 * 192 + 1
    with pytest.raises(ValueError, match="kernel"):
        gaussian(IMG.mean(-1), 1e6)
    with pytest.raises(ValueError, match="kernel"):
        gaussian_ksize((KERNEL_MAX + 5) / 6)


def test_seed_helper():
    assert check_seed(0) == 0 and check_seed(2**63 - 1) == 2**63 - 1
    g = np.random.default_rng(1)
    assert check_seed(g) is g
    for bad in (-1, 2**63, 1.0, "1", True, None):
        with pytest.raises(ValueError, match=re.escape("seed must be an integer in [0, 2**63 - 1]")):
            check_seed(bad)


def test_range_helper_formats_intervals():
    with pytest.raises(ValueError, match=re.escape("x must be in (0, 1), got 1.0")):
        check_range(1.0, "x", 0.0, 1.0, lo_open=True, hi_open=True)
    assert check_range(np.float32(0.5), "x", 0, 1) == 0.5


def test_torch_xdog_bounds():
    torch = pytest.importorskip("torch")
    pytest.importorskip("kornia")
    for kw, name in [(dict(sigma=1e6), "sigma"), (dict(k=1e6), "k"), (dict(phi=NAN), "phi"),
                     (dict(epsilon=INF), "epsilon")]:
        with pytest.raises(ValueError, match=name):
            filters.xdog_torch(torch.rand(1, 1, 8, 8), **kw)
