"""sketchify.paint's methods: coarse to fine (the default), the network in one pass, the direct
optimisation; and the command line's --method / --finetune-steps."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("torch")

import sketchify  # noqa: E402


@pytest.fixture(scope="module")
def photo():
    from sketchify.demo import sample_photo

    return np.ascontiguousarray(sample_photo("coffee")[::4, ::4])


def test_the_default_paints_coarse_to_fine_within_the_budget(photo):
    p = sketchify.paint(photo, strokes=120, size=96, finetune_steps=2)
    assert "levels" in p.info and sum(p.info["levels"]) == len(p.strokes) <= 120
    assert p.strokes.meta["brush"] == "coarse"
    big = sketchify.paint(photo, strokes=400, size=256, finetune_steps=0)
    assert len(big.info["levels"]) == 2 and sum(big.info["levels"]) <= 400 and big.info["levels"][1] > 0


def test_network_and_optimize_methods(photo):
    net = sketchify.paint(photo, method="network", finetune_steps=0, size=64)
    assert len(net.strokes) == 300 and "levels" not in net.info
    same = sketchify.paint(photo, painter="default", finetune_steps=0, size=64)  # a painter: the network method
    assert np.array_equal(net.render(64), same.render(64))
    opt = sketchify.paint(photo, method="optimize", strokes=20, size=32, steps=3)
    assert len(opt.strokes) == 20 and len(opt.info["loss"]) == 3 and opt.strokes.meta["brush"] == "medium"


def test_method_is_checked(photo):
    with pytest.raises(ValueError, match="method"):
        sketchify.paint(photo, method="fast")


def test_cli_method_and_finetune_steps(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(0)
    a = (rng.random((48, 64, 3)) * 80 + 120).astype(np.uint8)
    a[10:30, 12:40] = (200, 40, 30)
    src = tmp_path / "photo.png"
    Image.fromarray(a).save(src)
    run = [sys.executable, "-m", "sketchify", "paint", str(src), "-q", "--size", "64", "--strokes", "60"]
    r = subprocess.run(run + ["-o", str(tmp_path / "l.png"), "--finetune-steps", "1"], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "l.png").is_file()
    r = subprocess.run(run + ["-o", str(tmp_path / "o.png"), "--method", "optimize", "--steps", "2"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and (tmp_path / "o.png").is_file(), r.stderr
    r = subprocess.run(run + ["-o", str(tmp_path / "x.png"), "--finetune-steps", "-1"], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 2 and "--finetune-steps" in r.stderr and not (tmp_path / "x.png").exists()


def test_the_animations_frames_fit_before_any_painting():
    from sketchify._cli_commands import frames_every

    assert frames_every(None, 300, 512, (300, 400)) == 10  # about 30 frames
    assert frames_every(None, 2000, 1024, (682, 1024)) == 67
    huge = frames_every(None, 2000, 4096, (3000, 4000))  # 30 frames of 4096 x 3072 would not fit
    assert -(-2000 // huge) * 4096 * 3072 <= 2**25
    assert frames_every(5, 300, 256, (256, 256)) == 5
    with pytest.raises(ValueError, match="--frames-every 10 gives 200 frames"):
        frames_every(10, 2000, 1024, (682, 1024))
