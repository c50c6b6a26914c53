"""``sketchify compare`` as a user runs it, and the same command as ``python -m evaluation compare``
(the entry point that ``sketchify`` dispatches to)."""

import json
import subprocess
import sys

import numpy as np
import pytest

import sketchify.cli_tools
from sketchify import save_image
from test_cli import run

# evaluation.compare.main expands folders with sketchify.cli_tools.expand_inputs (public since issue 13;
# now in sketchify.cli_tools, the CLI helpers that other packages use)
_HAS_ENTRY = hasattr(sketchify.cli_tools, "expand_inputs")


def run_module(*args):
    return subprocess.run([sys.executable, "-m", "evaluation", "compare", *args], capture_output=True,
                          text=True, timeout=300)


RUNNERS = [pytest.param(lambda *a: run("compare", *a), id="sketchify"),
           pytest.param(run_module, id="python-m-evaluation",
                        marks=pytest.mark.skipif(not _HAS_ENTRY, reason="needs sketchify.cli_tools.expand_inputs"))]


def _photo_folder(tmp_path):
    d = tmp_path / "photos"
    d.mkdir()
    for i in range(2):
        img = np.full((50, 70, 3), 0.8, np.float32)
        img[10:40, 10 + 10 * i : 40 + 10 * i] = 0.2
        save_image(d / f"{i}.png", img)
    (d / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\nbroken")
    return d


@pytest.mark.parametrize("runner", RUNNERS)
def test_compare_folder_without_ground_truth(tmp_path, runner):
    d = _photo_folder(tmp_path)
    r = runner(str(d), "-o", str(tmp_path / "rep"), "--methods", "xdog", "cv2.pencilSketch", "-q")
    assert r.returncode == 1  # one photo failed; the others are in the report
    assert "bad.png" in r.stderr
    data = json.loads((tmp_path / "rep" / "results.json").read_text())
    assert set(data["photos"]) == {"0", "1"} and set(data["table"]) == {"xdog", "cv2.pencilSketch"}


@pytest.mark.parametrize("runner", RUNNERS)
@pytest.mark.parametrize("args, message", [
    ((), "give photos"),
    (("{tmp}", "--methods", "hed"), "unknown method"),
    (("{tmp}", "--thresholds", "0"), "--thresholds must be"),
    (("{tmp}", "--nproc", "65"), "--nproc must be"),
    (("{tmp}", "--subset", "0"), "--subset must be"),
    (("{tmp}", "--max-side", "0"), "--max-side must be"),
    (("--pairs", "{tmp}/absent"), "no such folder"),
])
def test_compare_rejects_nonsense(tmp_path, runner, args, message):
    (tmp_path / "a.png").write_bytes(b"")  # a folder with an image name in it
    args = [a.format(tmp=tmp_path) for a in args] + ["-o", str(tmp_path / "rep")]
    r = runner(*args)
    assert r.returncode == 2, r.stderr
    assert "sketchify compare: error:" in r.stderr and message in r.stderr
    assert not (tmp_path / "rep").exists()  # nothing written before the options are checked
