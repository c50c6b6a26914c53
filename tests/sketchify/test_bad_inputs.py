"""Table-driven bad input for every command, run as a user runs it (``sketchify.cli.main``).

Each case asserts: the exit status, a message on stderr that names the file or the parameter,
no traceback (an exception escaping ``main`` fails the test), nothing left behind in the
output area, and every input byte-for-byte unchanged.
"""

from __future__ import annotations

import hashlib
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sketchify.cli import main

try:
    import torch  # noqa: F401

    HAVE_TORCH = True
except ImportError:
    HAVE_TORCH = False


def _png_header(w: int, h: int) -> bytes:
    """A PNG that claims w x h pixels but holds no image data (a decompression-bomb header)."""
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    chunk = b"IHDR" + ihdr
    return (b"\x89PNG\r\n\x1a\n" + struct.pack(">I", len(ihdr)) + chunk
            + struct.pack(">I", zlib.crc32(chunk) & 0xFFFFFFFF))


@pytest.fixture
def area(tmp_path):
    """in/ with good and broken inputs; outputs go under out/ (which must stay absent)."""
    d = tmp_path / "in"
    d.mkdir()
    rng = np.random.default_rng(0)
    photo = (rng.random((24, 20, 3)) * 255).astype(np.uint8)
    photo[6:18, 5:15] = 30
    Image.fromarray(photo).save(d / "good.png")
    Image.fromarray(photo).save(d / "good.jpg")
    Image.fromarray(photo).save(d / "other.png")
    (d / "empty.png").write_bytes(b"")
    good = (d / "good.png").read_bytes()
    (d / "trunc.png").write_bytes(good[: len(good) // 2])
    (d / "garbage.jpg").write_bytes(bytes(rng.integers(0, 256, 4000, dtype=np.uint8)))
    (d / "text.png").write_text("this is not an image\n")
    (d / "bomb.png").write_bytes(_png_header(100_000, 100_000))
    (d / "emptydir").mkdir()
    (d / "afile").write_text("a file, not a folder")
    (d / "model.pt").write_bytes(b"not a checkpoint")
    return tmp_path


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


# (id, argv with {in} = the input folder, {out} = the output area, {area} = the folder holding
#  both and {edges} = the shipped outline network, exit status, needle that must be in stderr
#  (or a tuple of needles, each of which must be), needs torch)
CASES = [
    # --- files that cannot be read (the batch reports them: exit 1) ---
    ("missing-file", ["{in}/nosuch.jpg", "-o", "{out}/r.png", "-s", "ink"], 1, "nosuch.jpg", False),
    ("missing-file-folder-out", ["{in}/nosuch.jpg", "-o", "{out}", "-s", "ink"], 1, "nosuch.jpg", False),
    ("empty-file", ["{in}/empty.png", "-o", "{out}/r.png", "-s", "ink"], 1, "empty", False),
    ("truncated-png", ["{in}/trunc.png", "-o", "{out}/r.png", "-s", "ink"], 1, "trunc.png", False),
    ("garbage-jpg", ["{in}/garbage.jpg", "-o", "{out}/r.png", "-s", "ink"], 1, "garbage.jpg", False),
    ("text-as-png", ["{in}/text.png", "-o", "{out}/r.png", "-s", "ink"], 1, "text.png", False),
    ("bomb-header", ["{in}/bomb.png", "-o", "{out}/r.png", "-s", "ink"], 1, "bomb.png", False),
    ("max-pixels-small", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--max-pixels", "10"], 1,
     "good.png", False),
    ("dev-zero", ["/dev/zero", "-o", "{out}/r.png", "-s", "ink"], 1, "/dev/zero", False),
    ("input-is-folder-without-images", ["{in}/emptydir", "-o", "{out}", "-s", "ink"], 2, "emptydir", False),
    # --- nonsense options (exit 2 before any work) ---
    ("max-pixels-negative", ["{in}/good.png", "-o", "{out}/r.png", "--max-pixels", "-1"], 2, "--max-pixels", False),
    ("max-pixels-zero", ["{in}/good.png", "-o", "{out}/r.png", "--max-pixels", "0"], 2, "--max-pixels", False),
    ("max-side-zero", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--max-side", "0"], 2, "--max-side", False),
    ("max-side-huge", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--max-side", "1000000000"], 2,
     "--max-side", False),
    ("sigma-huge", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "sigma_c=1e6"], 2, "sigma_c", False),
    ("sigma-m-huge", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "sigma_m=1e6"], 2, "sigma_m", False),
    ("pre-sigma-huge", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "pre_sigma=1e6"], 2,
     "pre_sigma", False),
    ("xdog-sigma-huge", ["{in}/good.png", "-o", "{out}/r.png", "-s", "xdog", "--set", "sigma=1e6"], 2, "sigma", False),
    ("sigma-negative", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "sigma_c=-1"], 2, "sigma_c", False),
    ("sigma-text", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "sigma_c=abc"], 2, "sigma_c", False),
    ("unknown-param", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "nosuch=1"], 2, "nosuch", False),
    ("set-without-value", ["{in}/good.png", "-o", "{out}/r.png", "-s", "ink", "--set", "sigma_c"], 2, "KEY=VALUE", False),
    ("unknown-style", ["{in}/good.png", "-o", "{out}/r.png", "-s", "nosuch"], 2, "nosuch", False),
    ("stroke-width-inf", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--stroke-width", "inf"], 2,
     "--stroke-width", False),
    ("stroke-width-negative", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--stroke-width", "-1"], 2,
     "--stroke-width", False),
    ("tolerance-zero", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--tolerance", "0"], 2, "--tolerance", False),
    ("refine-steps-negative", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--refine-steps", "-5"], 2,
     "--refine-steps", False),
    ("refine-steps-400-digits", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--refine-steps", "1" + "0" * 400],
     2, "--refine-steps", False),
    ("paper-unknown", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--paper", "b9"], 2, "--paper", False),
    ("margin-nan", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--margin-mm", "nan"], 2, "--margin-mm", False),
    # --- outputs that cannot be what they say ---
    ("file-output-several-inputs", ["{in}/good.png", "{in}/other.png", "-o", "{out}/r.png", "-s", "ink"], 2,
     "folder", False),
    ("file-output-folder-input", ["{in}", "-o", "{out}/r.png", "-s", "ink"], 2, "folder", False),
    ("stdout-dash", ["{in}/good.png", "-o", "-", "-s", "ink"], 2, "standard output", False),
    ("parent-is-a-file", ["{in}/good.png", "-o", "{in}/afile/x.png", "-s", "ink"], 2, "afile", False),
    ("folder-output-is-a-file", ["{in}/good.png", "{in}/other.png", "-o", "{in}/afile", "-s", "ink"], 2,
     "afile", False),
    ("unknown-output-type", ["{in}/good.png", "-o", "{out}/r.xyz", "-s", "ink"], 2, ".xyz", False),
    ("output-is-the-input", ["{in}/good.png", "-o", "{in}/good.png", "-s", "ink"], 2, "good.png", False),
    ("dev-full-output", ["{in}/good.png", "-o", "/dev/full", "-s", "ink"], 2, "neither a regular file", False),
    ("existing-file-no-extension", ["{in}/good.png", "-o", "{in}/afile", "-s", "ink"], 2, "known extension", False),
    ("proc-output-folder", ["{in}/good.png", "{in}/other.png", "-o", "/proc/sketchify-new", "-s", "ink"], 2,
     "/proc/sketchify-new", False),
    # --- trace ---
    ("trace-png-output", ["trace", "{in}/good.png", "-o", "{out}/r.png"], 2, ".png", False),
    ("trace-threshold-range", ["trace", "{in}/good.png", "-o", "{out}/r.svg", "--threshold", "2"], 2,
     "--threshold", False),
    ("trace-threshold-text", ["trace", "{in}/good.png", "-o", "{out}/r.svg", "--threshold", "abc"], 2,
     "--threshold", False),
    ("trace-max-side-zero", ["trace", "{in}/good.png", "{in}/other.png", "-o", "{out}", "--max-side", "0"], 2,
     "--max-side", False),
    ("trace-empty-folder", ["trace", "{in}/emptydir", "-o", "{out}"], 2, "emptydir", False),
    ("trace-missing-file", ["trace", "{in}/nosuch.png", "-o", "{out}/r.svg"], 1, "nosuch.png", False),
    ("trace-folder-is-a-file", ["trace", "{in}/good.png", "{in}/other.png", "-o", "{in}/afile"], 2, "afile", False),
    ("trace-stroke-width-inf", ["trace", "{in}/good.png", "-o", "{out}/r.svg", "--stroke-width", "inf"], 2,
     "--stroke-width", False),
    # --- paint ---
    ("paint-width-huge", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--width", "100000000"], 2, "--width", True),
    ("paint-seed-huge", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--seed", "99999999999999999999999"], 2,
     "--seed", True),
    ("paint-strokes-zero", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--strokes", "0"], 2, "--strokes", True),
    ("paint-steps-negative", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--steps", "-1"], 2, "--steps", True),
    ("paint-size-huge", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--size", "100000"], 2, "--size", True),
    ("paint-painter-missing", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--painter", "{in}/nosuch.pt"], 2,
     "nosuch.pt", True),
    ("paint-painter-corrupt", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--painter", "{in}/model.pt"], 2,
     "model.pt", True),
    ("paint-vgg-missing", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--perceptual", "vgg16"], 2, "vgg", True),
    ("paint-animation-not-gif", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--animation", "{out}/a.png"], 2,
     "--animation", True),
    ("paint-unknown-output", ["paint", "{in}/good.png", "-o", "{out}/p.txt"], 2, ".txt", True),
    ("paint-missing-file", ["paint", "{in}/nosuch.png", "-o", "{out}/p.png", "--steps", "1"], 1, "nosuch.png", True),
    # --- compare ---
    ("compare-gt-missing", ["compare", "{in}/good.png", "-o", "{out}", "--gt", "/nonexistent-gt"], 2,
     "/nonexistent-gt", False),
    ("compare-bsds-missing", ["compare", "-o", "{out}", "--bsds", "/nonexistent-bsds"], 2, "/nonexistent-bsds", False),
    ("compare-thresholds-zero", ["compare", "{in}/good.png", "-o", "{out}", "--thresholds", "0"], 2,
     "--thresholds", False),
    ("compare-max-side-zero", ["compare", "{in}/good.png", "-o", "{out}", "--max-side", "0"], 2, "--max-side", False),
    ("compare-unknown-method", ["compare", "{in}/good.png", "-o", "{out}", "--methods", "nosuch"], 2, "nosuch", False),
    ("compare-output-is-a-file", ["compare", "{in}/good.png", "-o", "{in}/afile"], 2, "afile", False),
    ("compare-nothing-to-do", ["compare", "-o", "{out}"], 2, "--bsds", False),
    # --- demo, styles, the command line itself ---
    ("demo-unknown-photo", ["demo", "-o", "{out}", "--photo", "nosuch"], 2, "nosuch", False),
    ("demo-output-is-a-file", ["demo", "-o", "{in}/afile"], 2, "afile", False),
    ("no-arguments", [], 2, "usage", False),
    # --- a model file a user names is checked, used by the settings or not (issue 31, item 4) ---
    ("learned-model-not-a-checkpoint", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set",
                                        "model={in}/text.png"], 2, ("--set model", "text.png"), False),
    ("learned-model-missing", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set",
                               "model={in}/nosuch.pt"], 2, ("model", "nosuch.pt", "no such file"), False),
    ("learned-model-is-a-folder", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set",
                                   "model={in}/emptydir"], 2, ("model", "emptydir", "not a regular file"), False),
    ("learned-model-corrupt", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set",
                               "model={in}/model.pt"], 2, ("model", "model.pt"), False),
    ("learned-model-wrong-kind", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set",
                                  "model={edges}"], 2, ("--set model", "edges.pt", "translator"), True),
    ("learned-edges-missing", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "learned-pencil", "--set",
                               "edges={in}/nosuch.pt"], 2, ("--set edges", "nosuch.pt"), False),
    ("batch-learned-model-not-a-checkpoint", ["batch", "{in}", "-o", "{out}", "-s", "learned", "--set",
                                              "model={in}/garbage.jpg"], 2, ("--set model", "garbage.jpg"), False),
    # --- empty paths are refused naming the option (item 10) ---
    ("set-model-empty", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set", "model="], 2,
     ("--set model", "empty"), False),
    ("set-edges-empty", ["{in}/good.png", "-o", "{out}/r.png", "-s", "learned", "--set", "edges="], 2,
     ("--set edges", "empty"), False),
    ("paint-painter-empty", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--painter", ""], 2,
     ("--painter", "empty"), True),
    ("paint-vgg-weights-empty", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--perceptual", "vgg16",
                                 "--vgg-weights", ""], 2, ("--vgg-weights", "empty"), True),
    ("paint-vgg-weights-unused", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--vgg-weights",
                                  "{in}/model.pt"], 2, ("--vgg-weights", "--perceptual"), True),
    ("paint-texture-file-empty", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--texture-file", ""], 2,
     ("--texture-file", "empty"), True),
    ("paint-animation-empty", ["paint", "{in}/good.png", "-o", "{out}/p.png", "--animation", ""], 2,
     ("--animation", "empty"), True),
    ("input-empty-string", ["", "-o", "{out}/r.png", "-s", "ink"], 2, ("input", "empty"), False),
    ("output-empty-string", ["{in}/good.png", "-o", "", "-s", "ink"], 2, ("-o", "empty"), False),
    ("trace-output-empty-string", ["trace", "{in}/good.png", "-o", ""], 2, ("-o", "empty"), False),
    ("batch-scheduler-empty", ["batch", "{in}", "-o", "{out}", "--scheduler", ""], 2, ("--scheduler", "empty"),
     False),
    ("demo-output-empty-string", ["demo", "-o", ""], 2, ("-o", "empty"), False),
    # --- batch: the output folder and the input folder (item 5) ---
    ("batch-output-is-the-input", ["batch", "{in}", "-o", "{in}", "-s", "ink"], 2,
     ("is the input folder", "/in"), False),
    ("batch-input-inside-the-output", ["batch", "{in}", "-o", "{area}", "-s", "ink"], 2,
     ("inside the output folder", "/in"), False),
    # --- batch: a local cluster this machine can run (item 7) ---
    ("batch-workers-over-the-cores", ["batch", "{in}", "-o", "{out}", "--workers", "4096"], 2,
     ("--workers 4096", "core"), False),
    ("batch-threads-over-the-cores", ["batch", "{in}", "-o", "{out}", "--threads-per-worker", "1024"], 2,
     ("--threads-per-worker 1024", "core"), False),
    ("batch-memory-limit-tiny", ["batch", "{in}", "-o", "{out}", "--memory-limit", "1MB"], 2,
     ("--memory-limit 1MB", "at least"), False),
    ("batch-memory-limit-zero", ["batch", "{in}", "-o", "{out}", "--memory-limit", "0"], 2,
     ("--memory-limit 0", "at least"), False),
    ("batch-memory-limit-over-the-machine", ["batch", "{in}", "-o", "{out}", "--workers", "2", "--memory-limit",
                                             "100TB"], 2, ("--memory-limit 100TB", "machine"), False),
    # --- layers (item 8) ---
    ("layers-empty", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--layers", ""], 2, "--layers", False),
    ("layers-only-commas", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--layers", ",,"], 2, "--layers",
     False),
    ("layers-hatching-of-a-line-style", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "ink", "--layers", "hatching"],
     2, ("--layers hatching", "'ink'", "no hatching"), False),
    ("layers-hatching-with-hatching-off", ["{in}/good.png", "-o", "{out}/r.svg", "-s", "pencil", "--hatching", "off",
                                           "--layers", "outlines,hatching"], 2, ("--layers", "--hatching off"), False),
    ("batch-layers-hatching-of-a-line-style", ["batch", "{in}", "-o", "{out}", "--svg", "-s", "contour", "--layers",
                                               "hatching"], 2, ("--layers hatching", "'contour'"), False),
    ("batch-layers-empty", ["batch", "{in}", "-o", "{out}", "--svg", "--layers", ","], 2, "--layers", False),
    ("trace-layers-hatching", ["trace", "{in}/good.png", "-o", "{out}/r.svg", "--layers", "hatching"], 2,
     ("--layers hatching", "--hatching on"), False),
    # --- demo: an output folder that cannot be made (item 11) ---
    ("demo-output-under-proc", ["demo", "-o", "/proc/sketchify-new"], 2, "/proc/sketchify-new", False),
    ("demo-output-under-a-file", ["demo", "-o", "{in}/afile/demo"], 2, ("afile", "not a folder"), False),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input(case, area, capsys):
    name, argv, want_rc, needle, needs_torch = case
    if needs_torch and not HAVE_TORCH:
        pytest.skip("needs torch")
    inp, out = area / "in", area / "out"
    before = _snapshot(inp)
    edges = ""
    if "{edges}" in " ".join(argv):
        import gan

        edges = str(gan.DEFAULT_EDGES)
    args = [a.replace("{in}", str(inp)).replace("{out}", str(out)).replace("{area}", str(area))
            .replace("{edges}", edges) for a in argv]
    if name == "no-arguments":
        rc = main([])
    else:
        try:
            rc = main(args)
        except SystemExit as exc:  # argparse's own usage errors
            rc = exc.code
    err = capsys.readouterr().err
    assert rc == want_rc, f"{name}: exit {rc}, stderr: {err}"
    for n in (needle,) if isinstance(needle, str) else needle:
        assert n.lower() in err.lower(), f"{name}: {n!r} not in stderr: {err}"
    assert "Traceback" not in err
    assert not out.exists() or not any(out.rglob("*")), f"{name}: left {list(out.rglob('*'))}"
    assert _snapshot(inp) == before, f"{name}: an input changed"
    assert not list(inp.rglob("*.part")) and not list(area.rglob(".sk-*"))
    assert not Path("/proc/sketchify-new").exists()


def test_fifo_input_does_not_hang(area):
    """A FIFO with no writer must be refused, not block (run in a subprocess with a timeout)."""
    fifo = area / "in" / "pipe.png"
    os.mkfifo(fifo)
    r = subprocess.run([sys.executable, "-m", "sketchify", str(fifo), "-o", str(area / "out" / "r.png"),
                        "-s", "ink"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "pipe.png" in r.stderr and "Traceback" not in r.stderr
    assert not (area / "out").exists()


def test_same_stem_inputs_write_distinct_files(area, capsys):
    """a.png, a.jpg (and --save-ink's a_ink) into one folder: every input gets its own file."""
    inp, out = area / "in", area / "out"
    Image.open(inp / "good.png").save(inp / "good_ink.png")
    rc = main([str(inp / "good.png"), str(inp / "good.jpg"), str(inp / "good_ink.png"), "-o", str(out),
               "-s", "ink", "--save-ink", "-q"])
    assert rc == 0, capsys.readouterr().err
    names = sorted(p.name for p in out.iterdir())
    assert len(names) == 6 and len(set(names)) == 6, names
    assert "good_png.png" in names and "good_jpg.png" in names


def test_missing_input_with_file_output_creates_nothing(area, capsys):
    out = area / "result.png"
    assert main([str(area / "in" / "missing.jpg"), "-o", str(out), "-s", "ink"]) == 1
    assert not out.exists()
    # the corrected command writes the file itself, not result.png/photo.png
    assert main([str(area / "in" / "good.png"), "-o", str(out), "-s", "ink", "-q"]) == 0
    assert out.is_file()


def test_existing_output_file_is_replaced_by_trace_and_paint(area, capsys):
    target = area / "x.svg"
    target.write_text("old")
    assert main(["trace", str(area / "in" / "good.png"), "-o", str(target), "-q"]) == 0
    assert target.read_text().startswith("<?xml") or "<svg" in target.read_text()


def test_ctrl_c_exits_130_without_traceback(area, capsys, monkeypatch):
    import sketchify._api as api

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(api, "sketch", boom)
    rc = main([str(area / "in" / "good.png"), "-o", str(area / "out" / "r.png"), "-s", "ink"])
    err = capsys.readouterr().err
    assert rc == 130 and "interrupted" in err and "Traceback" not in err
    assert not list((area / "out").glob("*")) if (area / "out").exists() else True


def test_multiframe_gif_is_noted_once(area, capsys):
    frames = [Image.new("RGB", (20, 16), (i * 40, 0, 0)) for i in range(3)]
    gif = area / "in" / "anim.gif"
    frames[0].save(gif, save_all=True, append_images=frames[1:])
    assert main([str(gif), "-o", str(area / "r.png"), "-s", "ink", "-q"]) == 0
    err = capsys.readouterr().err
    assert err.count("only the first") == 1 and "anim.gif" in err


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    for cmd in ("sketch", "demo", "styles", "trace", "compare", "paint", "train", "train-painter"):
        assert cmd in text


def test_trace_help_documents_only_its_options(capsys):
    with pytest.raises(SystemExit):
        main(["trace", "--help"])
    text = capsys.readouterr().out
    assert "--style" not in text and "--format" not in text and "--threshold" in text


def test_demo_into_a_folder_that_cannot_be_written(area, capsys, monkeypatch):
    """A read-only output folder (or a write that fails part-way: root writes into read-only
    folders, so the failure is also staged) ends with a message and exit status 2."""
    ro = area / "readonly"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if os.geteuid() != 0:
            rc = main(["demo", "-o", str(ro / "demo")])
            err = capsys.readouterr().err
            assert rc == 2 and "readonly" in err and "Traceback" not in err, err
            rc = main(["demo", "-o", str(ro)])
            err = capsys.readouterr().err
            assert rc == 2 and "readonly" in err and "not writable" in err, err
    finally:
        ro.chmod(0o755)
    import sketchify.demo as demo

    def refuse(path, *a, **k):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(demo, "save_image", refuse)
    rc = main(["demo", "-o", str(area / "demo")])
    err = capsys.readouterr().err
    assert rc == 2 and "demo" in err and "Permission denied" in err and "Traceback" not in err, err
    assert not any((area / "demo").rglob("*"))
