"""``sketchify compare`` as a user runs it."""

import json

import numpy as np

from sketchify import save_image
from test_cli import run


def test_compare_folder_without_ground_truth(tmp_path):
    d = tmp_path / "photos"
    d.mkdir()
    for i in range(2):
        img = np.full((50, 70, 3), 0.8, np.float32)
        img[10:40, 10 + 10 * i : 40 + 10 * i] = 0.2
        save_image(d / f"{i}.png", img)
    (d / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\nbroken")
    r = run("compare", str(d), "-o", str(tmp_path / "rep"), "--methods", "xdog", "cv2.pencilSketch", "-q")
    assert r.returncode == 1  # one photo failed; the others are in the report
    assert "bad.png" in r.stderr
    data = json.loads((tmp_path / "rep" / "results.json").read_text())
    assert set(data["photos"]) == {"0", "1"} and set(data["table"]) == {"xdog", "cv2.pencilSketch"}


def test_compare_rejects_nonsense(tmp_path):
    r = run("compare", "-o", str(tmp_path / "rep"))
    assert r.returncode == 2 and "give photos" in r.stderr
    r = run("compare", str(tmp_path), "-o", str(tmp_path / "rep"), "--methods", "hed")
    assert r.returncode == 2 and "unknown method" in r.stderr
