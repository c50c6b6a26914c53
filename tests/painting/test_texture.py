"""Oil-paint texture: the thin-plate spline pins the texture to the stroke, a straight stroke
is not distorted, only the pixels under a stroke change, bad texture files are refused."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")

from painting import (TEXTURES, load_texture, make_texture, render_painting, render_textured,  # noqa: E402
                      stroke_frame, texture_frame, tps)
from vectorize import StrokeSet  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_the_spline_sends_the_texture_corners_to_the_offset_points():
    ctrl = np.array([[10.0, 40.0], [60.0, -5.0], [120.0, 50.0]])
    frame = stroke_frame(ctrl, 6.0, 11.0)
    H, W = 64, 256
    fwd = tps(texture_frame(H, W), frame)  # texture -> image
    corners = np.array([[0, 0], [W - 1, 0], [0, H - 1], [W - 1, H - 1]], float)
    n = len(frame) // 2 - 1
    want = frame[[0, n, n + 1, 2 * n + 1]]
    assert np.abs(fwd(corners) - want).max() < 1e-3
    # the offset points lie at the radius on both sides of the curve
    mid = (1 - 0.5) ** 2 * ctrl[0] + 2 * 0.25 * ctrl[1] + 0.25 * ctrl[2]
    r_mid = 0.5 * (6 + 11)
    assert abs(np.linalg.norm(frame[n // 2] - mid) - r_mid) < 1e-9
    assert abs(np.linalg.norm(frame[n + 1 + n // 2] - mid) - r_mid) < 1e-9


def test_a_straight_stroke_maps_the_texture_without_distortion():
    p0, p2 = np.array([20.0, 30.0]), np.array([140.0, 90.0])
    ctrl = np.stack([p0, (p0 + p2) / 2, p2])
    r = 8.0
    H, W = 32, 128
    fwd = tps(texture_frame(H, W), stroke_frame(ctrl, r, r))
    rng = np.random.default_rng(0)
    uv = np.stack([rng.uniform(0, W - 1, 200), rng.uniform(0, H - 1, 200)], 1)
    d = (p2 - p0) / np.linalg.norm(p2 - p0)
    nrm = np.array([-d[1], d[0]])
    affine = p0 + (uv[:, :1] / (W - 1)) * (p2 - p0) + ((uv[:, 1:] / (H - 1)) * 2 - 1) * r * nrm
    assert np.abs(fwd(uv) - affine).max() < 1e-6


@pytest.mark.parametrize("kind", TEXTURES)
def test_procedural_textures_are_seeded_and_in_range(kind):
    a, b = make_texture(kind, seed=3), make_texture(kind, seed=3)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    shade, alpha = a
    assert shade.shape == alpha.shape == (64, 256)
    assert 0.4 <= shade.min() and shade.max() <= 1.6 and 0.9 < shade.mean() < 1.1
    assert 0.8 <= alpha.min() and alpha.max() <= 1 and alpha[16:48, 64:192].mean() > 0.95
    assert shade.std() > 0.02  # a texture, not flat
    assert not np.array_equal(make_texture(kind, seed=4)[0], shade)


def _one_stroke(h=80, w=160):
    ctrl = np.array([[[20.0, 50.0], [80.0, 10.0], [140.0, 45.0]]], np.float32)
    return StrokeSet(ctrl, np.array([[7.0, 10.0]], np.float32), np.ones((1, 2), np.float32),
                     np.array([[0.7, 0.3, 0.1]], np.float32), meta={"width": w, "height": h})


def test_texture_changes_only_the_pixels_under_the_stroke():
    s = _one_stroke()
    flat = render_painting(s, 160, 80)
    oil = render_painting(s, 160, 80, texture="oil")
    assert flat.shape == oil.shape == (80, 160, 3)
    changed = np.abs(oil - flat).max(-1) > 1e-6
    assert changed.sum() > 200  # the texture shows
    # outside the stroke (beyond its radius + 8 softness widths) nothing changes: still white
    ys, xs = np.mgrid[:80, :160] + 0.5
    t = np.linspace(0, 1, 400)[:, None]
    c = s.control[0].astype(np.float64)
    curve = (1 - t) ** 2 * c[0] + 2 * (1 - t) * t * c[1] + t ** 2 * c[2]
    d = np.sqrt(((np.stack([xs, ys], -1)[:, :, None] - curve[None, None]) ** 2).sum(-1)).min(-1)
    outside = d > 10.0 + 8 * 0.5
    assert not changed[outside].any()
    assert np.all(oil[outside] == 1.0)
    # strength 0 is the flat painting (to the rasterizer's float tolerance)
    zero = render_painting(s, 160, 80, texture="oil", texture_strength=0.0)
    assert np.abs(zero - flat).max() < 0.01


def test_render_textured_lays_strokes_in_order():
    shade, alpha = np.ones((16, 64), np.float32), np.ones((16, 64), np.float32)
    ctrl = np.array([[[10, 20], [30, 20], [50, 20]], [[30, 5], [30, 20], [30, 35]]], np.float32)
    img = render_textured(ctrl, np.full((2, 2), 5.0), np.ones((2, 2)), np.array([[1, 0, 0], [0, 0, 1]]), 40, 60,
                          texture=(shade, alpha))
    assert img[20, 30, 2] > 0.9 and img[20, 30, 0] < 0.1  # the second (blue) on top at the crossing
    assert img[20, 12, 0] > 0.9 and img[20, 12, 2] < 0.1


def test_bad_texture_files_get_a_clear_error(tmp_path):
    from sketchcore.errors import ImageReadError
    from sketchcore.io import save_image

    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(ImageReadError, match="bad.png"):
        load_texture(bad)
    tiny = tmp_path / "tiny.png"
    save_image(tiny, np.full((4, 4), 0.5, np.float32))
    with pytest.raises(ValueError, match=r"4 x 4 px.*\[8, 4096\]"):
        load_texture(tiny)
    good = tmp_path / "canvas.png"
    save_image(good, np.random.default_rng(0).uniform(0.3, 1, (40, 120)).astype(np.float32))
    shade, alpha = load_texture(good)
    assert shade.shape == (40, 120) and abs(shade.mean() - 1) < 0.05 and np.all(alpha == 1)
    oil = render_painting(_one_stroke(), 160, 80, texture=good)
    assert oil.shape == (80, 160, 3)
    # the command line: exit 2, the flag and the file named, nothing written
    photo = tmp_path / "photo.png"
    save_image(photo, np.random.default_rng(1).uniform(0, 1, (32, 32, 3)).astype(np.float32))
    for tex, word in ((bad, "bad.png"), (tiny, "4 x 4")):
        r = subprocess.run([sys.executable, "-m", "sketchify", "paint", str(photo), "-o", str(tmp_path / "o.png"),
                            "--texture-file", str(tex), "--steps", "1"], capture_output=True, text=True, cwd=ROOT,
                           timeout=300)
        assert r.returncode == 2 and "--texture-file" in r.stderr and word in r.stderr, r.stderr
        assert "Traceback" not in r.stderr and not (tmp_path / "o.png").exists()
