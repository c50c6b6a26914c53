"""The core install (``pip install .``, no torch): every classical style, the learned styles on
ONNX Runtime (a core dependency since 2026-12-20), the demo, and clear one-line messages for
what needs the ``[torch]`` extra; without ONNX Runtime too (a platform without its wheels), the
learned styles say what to install.

In the full dev environment torch is hidden from a subprocess (``sys.modules['torch'] = None``
makes every ``import torch`` fail); CI also runs this module in a real core-only venv
(``.ci/run``), where torch is absent for real.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.core

_HIDE = "import sys; sys.modules['torch'] = None; sys.modules['kornia'] = None; "
_MAIN = "from sketchify.cli import main; sys.exit(main(sys.argv[1:]))"
#: also without ONNX Runtime: no runtime for the learned styles at all
_NO_RUNTIME = "sys.modules['onnxruntime'] = None; "


def _cli(*args, cwd=None, onnx=True):
    code = _HIDE + ("" if onnx else _NO_RUNTIME) + _MAIN
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


@pytest.fixture
def photo_file(tmp_path):
    rng = np.random.default_rng(0)
    a = (rng.random((40, 48, 3)) * 60 + 150).astype(np.uint8)
    a[10:30, 12:36] = 40
    p = tmp_path / "photo.png"
    Image.fromarray(a).save(p)
    return p


def test_demo_without_any_network_runtime_skips_learned_styles_in_one_line(tmp_path):
    r = _cli("demo", "-o", tmp_path / "demo", onnx=False)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "learned" in lines[0] and "sketchify[torch]" in lines[0]
    assert "onnxruntime" in lines[0]
    assert (tmp_path / "demo" / "gallery.png").is_file()
    assert (tmp_path / "demo" / "astronaut_ink.png").is_file()
    assert not (tmp_path / "demo" / "astronaut_learned.png").exists()


def test_default_style_without_any_network_runtime_is_ink(photo_file, tmp_path):
    r = _cli(photo_file, "-o", tmp_path / "out.png", "-q", onnx=False)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out.png").is_file()
    r = subprocess.run([sys.executable, "-c", _HIDE + _NO_RUNTIME + "import sketchify; print(sketchify.default_style())"],
                       capture_output=True, text=True)
    assert r.stdout.strip() == "ink", r.stderr


def test_without_torch_the_learned_styles_run_on_onnx_runtime(photo_file, tmp_path):
    pytest.importorskip("onnxruntime")
    r = subprocess.run([sys.executable, "-c", _HIDE + "import sketchify; print(sketchify.default_style())"],
                       capture_output=True, text=True)
    assert r.stdout.strip() == "learned", r.stderr
    for style in ("learned", "learned-pencil"):
        r = _cli(photo_file, "-o", tmp_path / f"{style}.png", "-s", style, "-q")
        assert r.returncode == 0, r.stderr
        assert (tmp_path / f"{style}.png").is_file()
    r = _cli(photo_file, "-o", tmp_path / "v1.png", "-s", "learned-pencil", "--set",
             f"model={Path(__file__).resolve().parents[2] / 'gan' / 'weights' / 'learned.pt'}", "-q")
    assert r.returncode == 2 and "sketchify[torch]" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_svg_without_torch(photo_file, tmp_path):
    r = _cli(photo_file, "-o", tmp_path / "out.svg", "-s", "contour", "-q")
    assert r.returncode == 0, r.stderr
    assert "<svg" in (tmp_path / "out.svg").read_text()


@pytest.mark.parametrize("args", [["paint", "{p}", "-o", "{o}/p.png"], ["{p}", "-o", "{o}/l.png", "-s", "learned"],
                                  ["train", "--bsds", "x"], ["train-painter", "--photos", "x"]])
def test_torch_commands_name_the_extra(args, photo_file, tmp_path):
    r = _cli(*[a.replace("{p}", str(photo_file)).replace("{o}", str(tmp_path)) for a in args], onnx=False)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "sketchify[torch]" in r.stderr and "Traceback" not in r.stderr
    assert not list(tmp_path.glob("*.png")) or [p.name for p in tmp_path.glob("*.png")] == ["photo.png"]
