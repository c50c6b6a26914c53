"""The layout of ``gan`` (see its package docstring): every public name lives in the room the
package says, the old import path of the painter still works, the shipped checkpoints load from
``gan/weights/``, and what moved into a room of its own (the CUFS faces of the line head, its
photometric jitter, the image listing of the datasets) behaves."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import gan  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
WEIGHTS = ROOT / "gan" / "weights"


def test_import_gan_is_cheap():
    code = "import sys, gan; print('torch' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "False", r.stderr


@pytest.mark.parametrize("name", gan.__all__)
def test_every_public_name_comes_from_its_room(name):
    obj = getattr(gan, name)
    room = gan._NAMES[name]
    mod = getattr(obj, "__module__", None)
    if mod is not None and not isinstance(obj, (str, Path, tuple)):  # classes and functions
        assert mod == f"gan.{room}" or mod.startswith(f"gan.{room}."), (name, mod)
    assert getattr(__import__(f"gan.{room}", fromlist=[name]), name) is obj


def test_one_checkpoint_error_for_every_room():
    from gan.edges import checkpoint as edges_ck
    from gan.painter import checkpoint as painter_ck
    from gan.translator import model

    assert edges_ck.CheckpointError is painter_ck.CheckpointError is model.CheckpointError is gan.CheckpointError


def test_shipped_checkpoints_load_from_gan_weights():
    assert gan.DEFAULT_EDGES == WEIGHTS / "edges.pt"
    assert gan.DEFAULT_MODEL == WEIGHTS / "learned.pt"
    assert gan.DEFAULT_PAINTER == WEIGHTS / "painter.pt"
    if not gan.DEFAULT_EDGES.exists():
        pytest.skip("the shipped weights are not in this checkout")
    net, meta = gan.load_edges(gan.DEFAULT_EDGES)
    assert net.tone_head is not None and net.line_head is not None and "arch" in meta
    tr, meta = gan.load_translator()
    assert meta["arch"]["in_channels"] == tr.in_channels
    painter, _ = gan.load_painter(gan.DEFAULT_PAINTER)
    assert painter.strokes > 0


def _cufs(root: Path, n: int):
    import cv2

    for part in ("photos", "sketches"):
        (root / "train" / part).mkdir(parents=True)
    for i in range(n):
        cv2.imwrite(str(root / "train" / "photos" / f"f{i}.png"), np.full((20, 16, 3), 10 * i, np.uint8))
        cv2.imwrite(str(root / "train" / "sketches" / f"f{i}.png"), np.full((20, 16), 250 - i, np.uint8))


def test_cufs_faces_hold_apart_a_seeded_fifth_of_each_subset(tmp_path):
    from gan import LineTrainConfig
    from gan.edges import cufs_faces

    _cufs(tmp_path / "a", 10)
    _cufs(tmp_path / "b", 5)
    cfg = LineTrainConfig(cufs=f"{tmp_path / 'a'}, {tmp_path / 'b'}", edges="e", out="o")
    sets = cufs_faces(cfg)
    assert sorted(sets) == ["a", "b"]
    (tr_a, va_a), (tr_b, va_b) = sets["a"], sets["b"]
    assert (len(tr_a), len(va_a), len(tr_b), len(va_b)) == (8, 2, 4, 1)
    name, photo, sketch = va_a[0]
    assert photo.dtype == np.uint8 and photo.shape == (20, 16, 3) and sketch.shape == (20, 16)
    assert not {n for n, *_ in tr_a} & {n for n, *_ in va_a}
    held = {n for n, *_ in va_a}
    assert held == {n for n, *_ in cufs_faces(cfg)["a"][1]}  # the same seed, the same faces
    none = cufs_faces(LineTrainConfig(cufs=str(tmp_path / "a"), edges="e", out="o", holdout_frac=0.0))
    assert len(none["a"][0]) == 10 and none["a"][1] == []


def test_photo_jitter_is_seeded_and_stays_in_range():
    from gan.edges.line_data import photo_jitter

    x = np.random.default_rng(1).random((12, 10, 3)).astype(np.float32)
    a = photo_jitter(x, np.random.default_rng(5))
    assert a.dtype == np.float32 and a.shape == x.shape and a.min() >= 0 and a.max() <= 1
    assert np.array_equal(a, photo_jitter(x, np.random.default_rng(5)))
    assert not np.array_equal(a, photo_jitter(x, np.random.default_rng(6)))


def test_image_files_lists_images_only(tmp_path):
    from gan.datasets import image_files

    for n in ("b.PNG", "a.jpg", "notes.txt", "c.webp"):
        (tmp_path / n).write_bytes(b"")
    assert [p.name for p in image_files(tmp_path)] == ["a.jpg", "b.PNG", "c.webp"]
    with pytest.raises(FileNotFoundError, match="not a folder"):
        image_files(tmp_path / "none")
