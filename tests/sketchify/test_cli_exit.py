"""How the ``sketchify`` process ends (:func:`sketchify.cli.run`): without the interpreter's
teardown, but with everything a user or a tool relies on at the end of a process: the exit
status, the flushed output streams, the ``atexit`` handlers, running threads joined, and a
profiler's report."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _python(code: str, *args, cwd=None):
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], cwd=cwd or ROOT,
                          capture_output=True, text=True, timeout=300)


def _run_cli(argv, before: str = "") -> str:
    """A process that runs ``sketchify ARGV`` as the console script does, after ``before``."""
    return (f"import sys\n{before}\nsys.argv = ['sketchify', *{list(map(str, argv))!r}]\n"
            "from sketchify.cli import run\nrun()\n")


def test_atexit_handlers_run_and_piped_stdout_is_flushed(tmp_path):
    mark = tmp_path / "atexit.txt"
    r = _python(_run_cli(["styles"], f"import atexit\natexit.register(lambda: open({str(mark)!r}, 'w').write('ran'))"))
    assert r.returncode == 0, r.stderr
    assert mark.read_text() == "ran"
    # stdout is a pipe here (block-buffered): every style's line arrives
    from sketchify import STYLES

    for name in STYLES:
        assert name in r.stdout


@pytest.mark.parametrize("argv, status", [(["missing.jpg", "-o", "x.png"], 1), (["--bogus"], 2)])
def test_exit_status_and_error_message_pass_through(tmp_path, argv, status):
    r = _python(_run_cli(argv), cwd=tmp_path)
    assert r.returncode == status
    assert "sketchify" in r.stderr


def test_a_running_thread_is_joined_before_the_end(tmp_path):
    mark = tmp_path / "thread.txt"
    before = ("import threading, time\n"
              f"def late():\n    time.sleep(0.5)\n    open({str(mark)!r}, 'w').write('done')\n"
              "threading.Thread(target=late).start()")
    r = _python(_run_cli(["styles"], before))
    assert r.returncode == 0, r.stderr
    assert mark.read_text() == "done"


def test_a_profilers_report_is_printed():
    r = subprocess.run([sys.executable, "-m", "cProfile", "-m", "sketchify", "styles"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "function calls" in r.stdout  # cProfile's report, printed after the module's run


def test_python_m_sketchify_writes_the_whole_output(tmp_path):
    import cv2

    photo = tmp_path / "in.png"
    rng = np.random.default_rng(0)
    cv2.imwrite(str(photo), (rng.random((64, 80, 3)) * 255).astype(np.uint8))
    out = tmp_path / "out.png"
    r = subprocess.run([sys.executable, "-m", "sketchify", str(photo), "-o", str(out), "-s", "xdog", "-q"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    img = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert img is not None and img.shape[:2] == (64, 80)
    assert not list(tmp_path.glob(".sk-*"))  # no partial file left beside it
