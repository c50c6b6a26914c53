"""Safe image I/O: every kind of input the contract names, and every bad input."""

import io
import os

import numpy as np
import pytest
from PIL import Image

import sketchify
from sketchify import ImageReadError, ImageTooLargeError, ImageWriteError, load_image, save_image


@pytest.fixture
def rgb8(rng):
    return (rng.random((30, 40, 3)) * 255).astype(np.uint8)


def _save(path, im, **kw):
    im.save(path, **kw)
    return path


def test_rgb_png_roundtrip(tmp_path, rgb8):
    p = _save(tmp_path / "a.png", Image.fromarray(rgb8))
    a = load_image(p)
    assert a.dtype == np.float32 and a.shape == (30, 40, 3)
    np.testing.assert_allclose(a, rgb8 / 255.0, atol=1e-6)


def test_grayscale_gives_rgb_or_gray(tmp_path, rgb8):
    p = _save(tmp_path / "g.png", Image.fromarray(rgb8[..., 0]))
    a = load_image(p)
    assert a.shape == (30, 40, 3) and np.all(a[..., 0] == a[..., 1])
    g = load_image(p, mode="gray")
    assert g.shape == (30, 40)
    np.testing.assert_allclose(g, rgb8[..., 0] / 255.0, atol=1e-5)


def test_rgba_composited_on_white(tmp_path):
    a = np.zeros((4, 4, 4), np.uint8)
    a[..., 3] = 0  # fully transparent black
    a[0, 0] = [0, 0, 0, 255]  # one opaque black pixel
    p = _save(tmp_path / "t.png", Image.fromarray(a, "RGBA"))
    img = load_image(p)
    assert np.all(img[1:, 1:] == 1.0) and np.all(img[0, 0] == 0.0)


def test_la_composited(tmp_path):
    a = np.zeros((4, 4, 2), np.uint8)
    a[..., 1] = 128
    p = _save(tmp_path / "la.png", Image.fromarray(a, "LA"))
    img = load_image(p)
    assert np.allclose(img, 1 - 128 / 255, atol=1e-3)


def test_palette_with_transparency(tmp_path, rgb8):
    im = Image.fromarray(rgb8).convert("P", palette=Image.ADAPTIVE, colors=16)
    p = _save(tmp_path / "p.png", im)
    assert load_image(p).shape == (30, 40, 3)
    im.info["transparency"] = 0
    p2 = _save(tmp_path / "pt.png", im, transparency=0)
    out = load_image(p2)
    idx = np.asarray(im) == 0
    if idx.any():
        assert np.all(out[idx] == 1.0)


def test_gif_palette(tmp_path, rgb8):
    p = _save(tmp_path / "a.gif", Image.fromarray(rgb8).convert("P"))
    assert load_image(p).shape == (30, 40, 3)


def test_16bit_gray(tmp_path):
    a = np.linspace(0, 65535, 64 * 8).reshape(8, 64).astype(np.uint16)
    p = _save(tmp_path / "g16.png", Image.fromarray(a))
    img = load_image(p, mode="gray")
    np.testing.assert_allclose(img, a / 65535.0, atol=1e-6)
    assert len(np.unique(img)) > 256  # precision kept


def test_16bit_rgb(tmp_path):
    import cv2

    a = np.zeros((6, 7, 3), np.uint16)
    a[..., 0] = 1000  # R
    a[..., 2] = 65535  # B
    p = tmp_path / "c16.png"
    cv2.imwrite(str(p), a[..., ::-1])  # OpenCV writes BGR
    img = load_image(p)
    assert img.shape == (6, 7, 3)
    np.testing.assert_allclose(img[0, 0], [1000 / 65535, 0, 1.0], atol=1e-6)


def test_cmyk_jpeg(tmp_path, rgb8):
    p = _save(tmp_path / "c.jpg", Image.fromarray(rgb8).convert("CMYK"))
    a = load_image(p)
    assert a.shape == (30, 40, 3)
    assert np.abs(a - rgb8 / 255).mean() < 0.1


def test_one_bit(tmp_path):
    a = np.zeros((5, 5), bool)
    a[2] = True
    p = _save(tmp_path / "b.png", Image.fromarray(a))
    g = load_image(p, mode="gray")
    assert set(np.unique(g)) == {0.0, 1.0}


def test_float_tiff(tmp_path):
    a = np.linspace(0, 4, 20, dtype=np.float32).reshape(4, 5)
    p = _save(tmp_path / "f.tif", Image.fromarray(a, "F"))
    g = load_image(p, mode="gray")
    assert g.max() == pytest.approx(1.0) and g.min() == 0.0


def test_exif_orientation(tmp_path):
    a = np.zeros((10, 20, 3), np.uint8)
    a[:, :10] = 255  # left half white
    im = Image.fromarray(a)
    exif = Image.Exif()
    exif[0x0112] = 6  # rotate 90 CW on display
    p = tmp_path / "o.jpg"
    im.save(p, exif=exif, quality=100)
    img = load_image(p)
    assert img.shape == (20, 10, 3)
    assert img[2, 5].mean() > 0.9 and img[-3, 5].mean() < 0.1  # white half now on top


def test_missing_empty_corrupt_truncated(tmp_path, rgb8):
    with pytest.raises(ImageReadError, match="no such file"):
        load_image(tmp_path / "nope.png")
    (tmp_path / "empty.png").write_bytes(b"")
    with pytest.raises(ImageReadError, match="empty"):
        load_image(tmp_path / "empty.png")
    (tmp_path / "junk.jpg").write_bytes(b"this is not an image at all" * 10)
    with pytest.raises(ImageReadError, match="not an image"):
        load_image(tmp_path / "junk.jpg")
    buf = io.BytesIO()
    Image.fromarray(rgb8).save(buf, format="PNG")
    (tmp_path / "trunc.png").write_bytes(buf.getvalue()[: len(buf.getvalue()) // 2])
    with pytest.raises(ImageReadError, match="truncated|corrupt"):
        load_image(tmp_path / "trunc.png")
    buf = io.BytesIO()
    Image.fromarray(rgb8).save(buf, format="JPEG")
    (tmp_path / "trunc.jpg").write_bytes(buf.getvalue()[:200])
    with pytest.raises(ImageReadError):
        load_image(tmp_path / "trunc.jpg")
    with pytest.raises(ImageReadError, match="directory"):
        load_image(tmp_path)


def test_error_names_file(tmp_path):
    (tmp_path / "x.png").write_bytes(b"\x89PNG\r\n\x1a\nbroken")
    with pytest.raises(ImageReadError) as ei:
        load_image(tmp_path / "x.png")
    assert "x.png" in str(ei.value) and isinstance(ei.value, sketchify.SketchifyError)


def test_pixel_limit_checked_before_decoding(tmp_path):
    p = _save(tmp_path / "big.png", Image.new("L", (400, 300)))
    with pytest.raises(ImageTooLargeError, match="120,000"):
        load_image(p, max_pixels=100_000)
    assert load_image(p, max_pixels=None).shape == (300, 400, 3)


def test_decompression_bomb_header(tmp_path):
    # a PNG whose header claims 100k x 100k pixels: refused from the header alone
    import struct
    import zlib

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"\x00" * 100)) + chunk(b"IEND", b"")
    (tmp_path / "bomb.png").write_bytes(png)
    with pytest.raises(ImageTooLargeError):
        load_image(tmp_path / "bomb.png")


def test_max_side(tmp_path, rgb8):
    p = _save(tmp_path / "a.png", Image.fromarray(rgb8))
    assert load_image(p, max_side=20).shape == (15, 20, 3)
    assert load_image(p, max_side=1000).shape == (30, 40, 3)
    with pytest.raises(ValueError):
        load_image(p, max_side=0)
    with pytest.raises(ValueError):
        load_image(p, mode="cmyk")


@pytest.mark.parametrize("ext", [".png", ".jpg", ".tif", ".webp", ".bmp"])
def test_save_formats(tmp_path, ext):
    img = np.tile(np.linspace(0, 1, 32, dtype=np.float32), (16, 1))
    p = save_image(tmp_path / f"o{ext}", img)
    back = load_image(p, mode="gray")
    assert back.shape == (16, 32)
    assert np.abs(back - img).mean() < 0.02
    assert [f for f in os.listdir(tmp_path) if f.endswith(".part")] == []


def test_save_is_atomic_on_failure(tmp_path, monkeypatch):
    p = tmp_path / "keep.png"
    save_image(p, np.zeros((4, 4), np.float32))
    before = p.read_bytes()
    from PIL import Image as PILImage

    def boom(self, *a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(PILImage.Image, "save", boom)
    with pytest.raises(ImageWriteError, match="disk full"):
        save_image(p, np.ones((4, 4), np.float32))
    assert p.read_bytes() == before  # the old file is intact
    assert [f for f in os.listdir(tmp_path) if f.endswith(".part")] == []


def test_save_refuses_input_and_bad_ext(tmp_path, rgb8):
    src = _save(tmp_path / "in.png", Image.fromarray(rgb8))
    before = src.read_bytes()
    with pytest.raises(ImageWriteError, match="input"):
        save_image(src, np.zeros((4, 4), np.float32), protect=[src])
    assert src.read_bytes() == before
    with pytest.raises(ImageWriteError, match="extension"):
        save_image(tmp_path / "x.svgz", np.zeros((4, 4), np.float32))
    with pytest.raises(ValueError):
        save_image(tmp_path / "n.png", np.full((4, 4), np.nan, np.float32))
    with pytest.raises(TypeError):
        save_image(tmp_path / "i.png", np.zeros((4, 4), np.int64))


def test_saved_file_has_normal_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        p = save_image(tmp_path / "m.png", np.zeros((3, 3), np.float32))
    finally:
        os.umask(old)
    assert (p.stat().st_mode & 0o777) == 0o644


def test_save_creates_parent(tmp_path):
    p = save_image(tmp_path / "a" / "b" / "c.png", np.zeros((3, 3, 3), np.float32))
    assert p.exists()
