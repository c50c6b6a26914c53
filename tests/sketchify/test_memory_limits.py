"""Inputs too big for the machine are refused before the work (issue 31: items 1, 2, 9, 12), and
the learned styles draw one-pixel-thin photos (item 3)."""

import os
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

import sketchcore.memory as memory
import sketchify
from sketchify import MemoryLimitError

#: a laptop's memory, so the refusal does not depend on the machine the tests run on
LAPTOP = "8G"


def white_png(path, width: int, height: int) -> None:
    """A one-bit white PNG written row by row (what ``Image.new("1", ...).save`` writes, in a
    fraction of its time): IHDR, one zlib stream of filter-0 rows of 0xFF, IEND."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    z = zlib.compressobj(9)
    row = b"\x00" + b"\xff" * ((width + 7) // 8)
    block = row * 256
    idat = [z.compress(block) for _ in range(height // 256)] + [z.compress(row * (height % 256)), z.flush()]
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0))
                + chunk(b"IDAT", b"".join(idat)) + chunk(b"IEND", b""))


@pytest.fixture(scope="module")
def bomb(tmp_path_factory):
    """A 30000 x 30000 one-bit white PNG: about 110 KB on disk, 900 Mpx (10.8 GB as float32 RGB)."""
    p = tmp_path_factory.mktemp("bomb") / "big.png"
    white_png(p, 30000, 30000)
    return p


def test_white_png_is_what_pillow_reads(tmp_path):
    p = tmp_path / "w.png"
    white_png(p, 37, 300)
    with Image.open(p) as im:
        assert im.mode == "1" and im.size == (37, 300)
        assert np.asarray(im).all()


@pytest.fixture
def tiny_memory(monkeypatch):
    """The machine has 1 MB free."""
    monkeypatch.setattr(memory, "available_memory", lambda: 2**20)


def _cli(*args, env=None):
    cmd = [sys.executable, "-m", "sketchify", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, env={**os.environ, **(env or {})})


def test_cli_refuses_the_pixel_bomb_before_decoding(tmp_path, bomb):
    before = bomb.read_bytes()
    out = tmp_path / "x.png"
    # the CLI's own entry point in a subprocess, timed after the imports (a busy machine's
    # interpreter start is not what the issue times)
    timed = ("import sys, time; import sketchify.cli as cli; t = time.perf_counter(); rc = cli.main(sys.argv[1:]); "
             "print(f'SECONDS {time.perf_counter() - t:.3f}', file=sys.stderr); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", timed, str(bomb), "-o", str(out), "-s", "ink", "--max-side", "full"],
                       capture_output=True,
                       text=True, timeout=120, env={**os.environ, memory.MEMORY_ENV: LAPTOP})
    assert r.returncode != 0
    assert "big.png" in r.stderr and "--max-side" in r.stderr and "GB" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists() and bomb.read_bytes() == before
    took = float(r.stderr.rsplit("SECONDS", 1)[1])
    assert took < 2.0, took  # decoding it alone would take many seconds and 17 GB
    # as a user runs it: at the default working size the decode would fit, and the pixel limit refuses it
    r = _cli(str(bomb), "-o", str(out), "-s", "ink", env={memory.MEMORY_ENV: LAPTOP})
    assert r.returncode != 0 and "--max-pixels" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() and bomb.read_bytes() == before


def test_api_refuses_the_pixel_bomb(bomb):
    os.environ[memory.MEMORY_ENV] = LAPTOP
    try:
        with pytest.raises(MemoryLimitError, match="big.png.*GB.*max_side"):
            sketchify.sketch(bomb, style="ink")
        with pytest.raises(MemoryLimitError, match="big.png"):
            sketchify.trace(bomb)
        with pytest.raises(MemoryError):  # what catches MemoryError (or ValueError) catches it
            sketchify.sketch(str(bomb), style="pencil", max_side=30000)
    finally:
        del os.environ[memory.MEMORY_ENV]


def test_style_estimate_is_checked_after_max_side(photo, tiny_memory):
    with pytest.raises(MemoryLimitError, match=r"not enough memory: style 'ink' at 128x96.*max_side"):
        sketchify.sketch(photo, style="ink")


def test_every_entry_point_refuses_when_the_estimate_is_too_big(tmp_path, photo, tiny_memory):
    p = tmp_path / "photo.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(p)
    with pytest.raises(MemoryLimitError, match="photo.png"):
        sketchify.sketch(p)
    with pytest.raises(MemoryLimitError, match="tracing"):
        sketchify.trace(np.ones((400, 400), np.float32))  # 8 MB by the table
    with pytest.raises(MemoryLimitError):
        sketchify.vectorize(photo, style="ink")
    with pytest.raises(MemoryLimitError, match="strokes.*--strokes.*--size"):
        sketchify.paint(photo, strokes=10000, size=1024, steps=1, method="optimize")
    with pytest.raises(MemoryLimitError, match="strokes.*--strokes"):
        sketchify.paint(photo, strokes=10000, size=1024)  # coarse to fine: its fine-tune and its renders


def test_paint_estimate_refuses_before_any_step(photo, monkeypatch):
    need = memory.estimate_bytes("paint", 10000 * 1024 * 768)
    monkeypatch.setattr(memory, "available_memory", lambda: need // 2)
    t0 = time.perf_counter()
    with pytest.raises(MemoryLimitError, match="painting 10000 strokes on a 1024x768 canvas"):
        sketchify.paint(photo, strokes=10000, size=1024, steps=1, method="optimize")
    assert time.perf_counter() - t0 < 5


def test_torch_out_of_memory_becomes_a_memory_limit_error(photo, monkeypatch):
    import painting

    def oom(*a, **k):
        raise RuntimeError("[enforce fail at alloc_cpu.cpp:117] . DefaultCPUAllocator: can't allocate memory: "
                           "you tried to allocate 123456789 bytes.")

    monkeypatch.setattr(painting, "paint", oom)
    with pytest.raises(MemoryLimitError, match="ran out of memory.*fewer strokes"):
        sketchify.paint(photo, strokes=8, size=32, steps=1, method="optimize")
    monkeypatch.setattr(painting, "paint_levels", oom)
    with pytest.raises(MemoryLimitError, match="ran out of memory.*fewer strokes"):
        sketchify.paint(photo, strokes=8, size=32)

    def other(*a, **k):
        raise RuntimeError("some other failure")

    monkeypatch.setattr(painting, "paint", other)
    monkeypatch.setattr(painting, "paint_levels", other)
    with pytest.raises(RuntimeError, match="some other failure"):
        sketchify.paint(photo, strokes=8, size=32, steps=1)


def test_cli_paint_says_the_memory_error_without_traceback(tmp_path, photo):
    p = tmp_path / "photo.png"
    Image.fromarray((photo * 255).astype(np.uint8)).save(p)
    r = _cli("paint", str(p), "-o", str(tmp_path / "x.png"), "--strokes", "10000", "--size", "1024",
             "--steps", "1", env={memory.MEMORY_ENV: "1M"})
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert "--strokes" in r.stderr and "photo.png" in r.stderr, r.stderr
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("shape", [(1, 1), (5000, 1), (1, 5000), (2, 2), (1, 3), (3, 1)])
@pytest.mark.parametrize("style", ["learned", "learned-pencil"])
def test_learned_draws_one_pixel_thin_photos(shape, style):
    pytest.importorskip("torch")
    img = np.random.default_rng(0).random((*shape, 3)).astype(np.float32)
    res = sketchify.sketch(img, style=style)
    assert res.ink.shape == shape and np.isfinite(res.ink).all()


def test_texture_limit_names_what_lifts_it(tmp_path):
    from painting import load_texture

    p = tmp_path / "huge.png"
    Image.new("L", (5000, 4000), 128).save(p)
    with pytest.raises(sketchify.ImageTooLargeError) as ei:
        load_texture(p)
    msg = str(ei.value)
    assert "4096 px" in msg and "scale the texture down" in msg
    assert "pass a larger" not in msg  # --max-pixels does not lift it


def test_web_upload_limit_names_what_lifts_it():
    pytest.importorskip("fastapi")
    from sketchify.web._server import Limits, load_upload

    import io

    buf = io.BytesIO()
    Image.new("1", (3000, 3000), 1).save(buf, format="PNG")
    with pytest.raises(sketchify.ImageTooLargeError) as ei:
        load_upload(buf.getvalue(), Limits(max_pixels=1_000_000))
    reason = ei.value.reason
    assert "upload a smaller photo" in reason and "Limits(max_pixels" in reason
    assert "--max-pixels" not in reason
