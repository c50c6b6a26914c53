"""The CLI run as a user runs it: a real subprocess of the installed entry point."""

import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from sketchify import load_image


def run(*args, cwd=None):
    exe = shutil.which("sketchify")
    cmd = [exe, *args] if exe else [sys.executable, "-m", "sketchify", *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture
def photo_file(tmp_path, photo):
    p = tmp_path / "photo.jpg"
    Image.fromarray((photo * 255).astype(np.uint8)).save(p, quality=95)
    return p


def test_single_file_pencil(tmp_path, photo_file):
    out = tmp_path / "out.png"
    r = run(str(photo_file), "-o", str(out), "--style", "pencil")
    assert r.returncode == 0, r.stderr
    img = load_image(out, mode="gray")
    assert img.shape == (96, 128)
    assert 0.3 < img.mean() < 0.98  # mostly paper, some graphite


def test_overrides_and_max_side(tmp_path, photo_file):
    out = tmp_path / "o.jpg"
    r = run(str(photo_file), "-o", str(out), "--style", "xdog", "--set", "epsilon=0.8",
            "--max-side", "64", "--save-ink")
    assert r.returncode == 0, r.stderr
    assert load_image(out).shape[:2] == (48, 64)
    assert (tmp_path / "o_ink.png").exists()


def test_bad_parameter_fails_fast(tmp_path, photo_file):
    r = run(str(photo_file), "-o", str(tmp_path / "x.png"), "--style", "ink", "--set", "sigma_c=-2")
    assert r.returncode == 2 and "sigma_c" in r.stderr
    r = run(str(photo_file), "-o", str(tmp_path / "x.png"), "--set", "nonsense=1")
    assert r.returncode == 2 and "unknown parameter" in r.stderr
    r = run(str(photo_file), "-o", str(tmp_path / "x.png"), "--style", "nope")
    assert r.returncode == 2 and "style must be one of" in r.stderr
    r = run(str(photo_file), "-o", str(tmp_path / "x.png"), "--set", "novalue")
    assert r.returncode == 2 and "KEY=VALUE" in r.stderr
    assert not (tmp_path / "x.png").exists()


def test_batch_continues_past_bad_file(tmp_path, photo_file):
    bad = tmp_path / "broken.jpg"
    bad.write_bytes(b"not a jpeg")
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    other = tmp_path / "second.png"
    Image.fromarray(np.full((20, 30, 3), 200, np.uint8)).save(other)
    outdir = tmp_path / "sketches"
    r = run(str(photo_file), str(bad), str(empty), str(other), "-o", str(outdir))
    assert r.returncode == 1
    assert (outdir / "photo.png").exists() and (outdir / "second.png").exists()
    assert "2 of 4 input(s) failed" in r.stderr
    assert "broken.jpg" in r.stderr and "empty.png" in r.stderr
    assert bad.read_bytes() == b"not a jpeg"  # inputs untouched


def test_folder_input(tmp_path, photo_file):
    outdir = tmp_path / "out"
    r = run(str(tmp_path), "-o", str(outdir), "--style", "contour", "-q")
    assert r.returncode == 0, r.stderr
    assert (outdir / "photo.png").exists()


def test_never_overwrites_input(tmp_path):
    src = tmp_path / "in.png"
    Image.fromarray(np.full((20, 20, 3), 90, np.uint8)).save(src)
    before = src.read_bytes()
    r = run(str(src), "-o", str(src))
    assert r.returncode == 2 and "refusing to overwrite" in r.stderr
    assert src.read_bytes() == before


def test_styles_and_demo(tmp_path):
    r = run("styles")
    assert r.returncode == 0
    for name in ("ink", "pencil", "contour", "xdog"):
        assert name in r.stdout
    r = run("demo", "-o", str(tmp_path / "demo"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "demo" / "gallery.png").exists()
    assert (tmp_path / "demo" / "astronaut_pencil.png").exists()


def test_missing_input_and_help(tmp_path):
    r = run(str(tmp_path / "missing.jpg"), "-o", str(tmp_path / "o.png"))
    assert r.returncode == 1 and "no such file" in r.stderr
    r = run()
    assert r.returncode == 2


def test_photo_to_svg_and_trace(tmp_path, photo_file):
    import io

    cairosvg = pytest.importorskip("cairosvg")
    out = tmp_path / "out.svg"
    r = run(str(photo_file), "-o", str(out), "--style", "contour", "--paper", "a5", "--detail", "low")
    assert r.returncode == 0, r.stderr
    text = out.read_text()
    assert text.startswith("<?xml") and 'width="210mm"' in text and "<path" in text
    # a real renderer draws it (cairosvg: resvg-py 0.5 rejects mm-sized SVG)
    png = cairosvg.svg2png(bytestring=text.encode(), output_width=420, background_color="#ffffff")
    page = np.asarray(Image.open(io.BytesIO(png)).convert("L"))
    assert page.shape[1] == 420 and page.min() < 100 and np.median(page) > 200
    # trace the rendered PNG sketch of the same photo back into strokes
    sk = tmp_path / "sketch.png"
    assert run(str(photo_file), "-o", str(sk), "--style", "ink").returncode == 0
    r = run("trace", str(sk), "-o", str(tmp_path / "traced.svg"), "--min-length", "5")
    assert r.returncode == 0, r.stderr
    assert "segments" in r.stdout and "pen-up travel" in r.stdout
    r = run("trace", str(sk), "-o", str(tmp_path / "x.svg"), "--paper", "b9")
    assert r.returncode == 2 and "--paper" in r.stderr
    blank = tmp_path / "blank.png"
    Image.fromarray(np.full((30, 30), 255, np.uint8)).save(blank)
    r = run("trace", str(blank), "-o", str(tmp_path / "blank.svg"))
    assert r.returncode == 0 and "0 segments" in r.stdout


def test_big_photos_are_drawn_at_the_default_working_size_unless_full(tmp_path, capsys):
    from sketchify.cli import main
    from sketchify.cli_tools import DEFAULT_MAX_SIDE

    w = DEFAULT_MAX_SIDE + 100
    h = w * 3 // 4
    rng = np.random.default_rng(0)
    big = tmp_path / "big.png"
    Image.fromarray((rng.random((h, w)) * 255).astype(np.uint8)).save(big)
    assert main([str(big), "-o", str(tmp_path / "a.png"), "-s", "xdog", "-q"]) == 0
    err = capsys.readouterr().err
    assert load_image(tmp_path / "a.png").shape[:2] == (round(h * DEFAULT_MAX_SIDE / w), DEFAULT_MAX_SIDE)
    assert "default working size" in err and "--max-side full" in err
    assert main([str(big), "-o", str(tmp_path / "b.png"), "-s", "xdog", "-q", "--max-side", "full"]) == 0
    assert load_image(tmp_path / "b.png").shape[:2] == (h, w)
    assert "default working size" not in capsys.readouterr().err
    with pytest.raises(SystemExit) as e:
        main([str(big), "-o", str(tmp_path / "c.png"), "-s", "xdog", "--max-side", "lots"])
    assert e.value.code == 2
    assert "'full'" in capsys.readouterr().err


def test_a_raster_run_loads_neither_the_tracer_nor_scipy_sparse(tmp_path, photo_file):
    """Cold start: an ink PNG needs no vectorize (0.4 s of imports) and no scipy.sparse (0.3 s)."""
    code = ("import sys; import sketchify.cli as c; rc = c.main(sys.argv[1:]); "
            "print('LOADED', sorted(m for m in ('vectorize', 'scipy.sparse', 'torch') if m in sys.modules)); "
            "sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code, str(photo_file), "-o", str(tmp_path / "o.png"), "-s", "ink", "-q"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "LOADED []" in r.stdout, r.stdout


def test_a_learned_raster_run_loads_no_ink_or_vector_extras(tmp_path, photo_file):
    """Cold start of the default style: no numexpr (the ink style's ETF needs it), no psutil (the
    memory check reads /proc/meminfo on Linux), no tracer, no SciPy."""
    code = ("import sys; import sketchify.cli as c; rc = c.main(sys.argv[1:]); "
            "print('LOADED', sorted(m for m in ('vectorize', 'numexpr', 'scipy', 'skimage')"
            " + (('psutil',) if sys.platform.startswith('linux') else ()) if m in sys.modules)); "
            "sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code, str(photo_file), "-o", str(tmp_path / "o.png"), "-s", "learned",
                        "-q"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "LOADED []" in r.stdout, r.stdout
