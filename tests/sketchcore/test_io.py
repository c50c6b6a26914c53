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


# --- reliability: non-regular inputs, byte limit, Pillow's bomb limit, EXIF, frames, saves ---

import errno  # noqa: E402
import socket  # noqa: E402
import struct  # noqa: E402
import warnings  # noqa: E402
import zlib  # noqa: E402

from PIL import ImageOps  # noqa: E402

from sketchcore import io as _io  # noqa: E402
from sketchcore.errors import MultiFrameWarning  # noqa: E402


def _chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))


def _header_only_png(w, h):
    """A PNG whose header claims w x h gray pixels but whose data stops after a few rows."""
    png = b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
    return png + _chunk(b"IDAT", zlib.compress(b"\x00" * 100)) + _chunk(b"IEND", b"")


def _no_open(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("the loader opened a file it should have refused from stat()")

    monkeypatch.setattr(_io.os, "open", refuse)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_character_device_refused_before_opening(monkeypatch):
    _no_open(monkeypatch)
    with pytest.raises(ImageReadError, match=r"/dev/zero.*character device.*not a regular file"):
        load_image("/dev/zero")
    with pytest.raises(ImageReadError, match="character device"):
        load_image("/dev/zero", max_pixels=None)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_fifo_without_writer_refused_not_hanging(tmp_path, monkeypatch):
    f = tmp_path / "pipe.png"
    os.mkfifo(f)
    _no_open(monkeypatch)
    with pytest.raises(ImageReadError, match=r"pipe\.png.*FIFO"):
        load_image(f)


@pytest.mark.skipif(not hasattr(socket, "AF_UNIX"), reason="needs unix sockets")
def test_socket_refused(tmp_path):
    path = tmp_path / "s.png"
    if len(str(path)) > 100:
        pytest.skip("tmp path too long for a unix socket")
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        s.bind(str(path))
        with pytest.raises(ImageReadError, match=r"s\.png.*socket"):
            load_image(path)
    finally:
        s.close()


def test_file_larger_than_byte_limit_refused_unread(tmp_path, monkeypatch):
    p = tmp_path / "huge.png"
    limit = _io.input_byte_limit(1000)
    with open(p, "wb") as f:  # sparse: costs no disk, and must not be read
        f.write(_header_only_png(10, 10))
        f.truncate(limit + 1)
    _no_open(monkeypatch)
    with pytest.raises(ImageTooLargeError, match=r"huge\.png.*bytes.*1,000 pixels"):
        load_image(p, max_pixels=1000)
    assert _io.input_byte_limit(None) is None
    assert _io.input_byte_limit(DEFAULT := sketchify.DEFAULT_MAX_PIXELS) >= 8 * DEFAULT


@pytest.mark.parametrize("bad", [-1, 0, True, False, 1.5, 1e6, "100"])
def test_max_pixels_validated(tmp_path, rgb8, bad):
    p = _save(tmp_path / "a.png", Image.fromarray(rgb8))
    with pytest.raises(ValueError, match="max_pixels"):
        load_image(p, max_pixels=bad)


@pytest.mark.parametrize("bad", [-3, 0, True, 2.0, "8"])
def test_max_side_validated_before_reading(tmp_path, bad):
    with pytest.raises(ValueError, match="max_side"):
        load_image(tmp_path / "does-not-exist.png", max_side=bad)


def test_numpy_integer_limits_accepted(tmp_path, rgb8):
    p = _save(tmp_path / "a.png", Image.fromarray(rgb8))
    assert load_image(p, max_pixels=np.int64(10_000), max_side=np.int32(20)).shape == (15, 20, 3)


def test_pillow_bomb_limit_does_not_apply(tmp_path, rgb8, monkeypatch):
    """Our max_pixels is the only limit: Pillow's (here made tiny) never fires, and is restored."""
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)
    p = _save(tmp_path / "s.png", Image.new("RGB", (100, 100), (10, 20, 30)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_image(p, max_pixels=1_000_000).shape == (100, 100, 3)
        assert load_image(p, max_pixels=None).shape == (100, 100, 3)
    frames = [Image.new("RGB", (100, 100), c) for c in ((255, 0, 0), (0, 0, 255))]
    g = tmp_path / "anim.gif"
    frames[0].save(g, save_all=True, append_images=frames[1:])
    with pytest.warns(MultiFrameWarning):
        assert load_image(g, max_pixels=1_000_000).shape == (100, 100, 3)
    with pytest.raises(ImageTooLargeError, match=r"10,000 pixels exceeds the limit of 5,000"):
        load_image(p, max_pixels=5000)
    assert Image.MAX_IMAGE_PIXELS == 1000  # restored after every call


@pytest.mark.parametrize("w,h", [(10000, 9500), (15000, 15000)])  # 95 and 225 Mpx
def test_large_photo_passes_header_check(tmp_path, w, h):
    # header-only files: passing the pixel check, they fail later as truncated data, not as
    # Pillow's 89 Mpx decompression bomb
    p = tmp_path / "big.png"
    p.write_bytes(_header_only_png(w, h))
    with pytest.raises(ImageReadError, match="truncated|corrupt") as ei:
        load_image(p, mode="gray")
    assert not isinstance(ei.value, ImageTooLargeError)
    with pytest.raises(ImageTooLargeError, match=r"exceeds the limit of 90,000,000"):
        load_image(p, max_pixels=90_000_000)


def _exif(o):
    exif = Image.Exif()
    exif[0x0112] = o
    return exif


def _asym(h=10, w=20):
    a = np.zeros((h, w), np.uint8)
    a[:, : w // 2] = 255  # left half white
    a[: h // 3, :] = 128  # a gray band on top: every flip / rotation differs
    a[0, 0] = 40
    return a


@pytest.mark.parametrize("o", range(1, 9))
def test_every_orientation_matches_pillow(tmp_path, o):
    a = np.stack([_asym()] * 3, -1)
    p = tmp_path / "o.png"
    Image.fromarray(a).save(p, exif=_exif(o))
    ref = np.asarray(ImageOps.exif_transpose(Image.open(p)).convert("RGB"), np.float32) / 255
    np.testing.assert_array_equal(load_image(p), ref)


def test_16bit_png_exif_orientation(tmp_path):
    import cv2

    a8 = _asym()
    Image.fromarray(a8).save(tmp_path / "o8.png", exif=_exif(6))
    ref = load_image(tmp_path / "o8.png", mode="gray")
    assert ref.shape == (20, 10)
    # 16-bit gray, written by Pillow with its EXIF
    Image.fromarray(a8.astype(np.uint16) * 257).save(tmp_path / "o16.png", exif=_exif(6))
    np.testing.assert_allclose(load_image(tmp_path / "o16.png", mode="gray"), ref, atol=1e-6)
    # 16-bit RGB (the OpenCV path): an eXIf chunk inserted after IHDR
    ok, buf = cv2.imencode(".png", np.stack([a8.astype(np.uint16) * 257] * 3, -1))
    data = buf.tobytes()
    exif = _exif(6).tobytes()
    data = data[:33] + _chunk(b"eXIf", exif) + data[33:]
    (tmp_path / "c16.png").write_bytes(data)
    img = load_image(tmp_path / "c16.png")
    assert img.shape == (20, 10, 3)
    np.testing.assert_allclose(img[..., 0], ref, atol=1e-6)


def test_float_tiff_exif_orientation(tmp_path):
    a = _asym().astype(np.float32) / 255
    Image.fromarray(a, "F").save(tmp_path / "f.tif", exif=_exif(8))
    Image.fromarray(_asym()).save(tmp_path / "o8.png", exif=_exif(8))
    np.testing.assert_allclose(load_image(tmp_path / "f.tif", mode="gray"),
                               load_image(tmp_path / "o8.png", mode="gray"), atol=1e-6)


def test_animated_gif_warns_first_frame(tmp_path):
    frames = [Image.new("P", (8, 6), i) for i in range(3)]
    for i, f in enumerate(frames):
        f.putpalette([0, 0, 0, 255, 255, 255, 128, 128, 128] + [0] * 759)
    p = tmp_path / "anim.gif"
    frames[0].save(p, save_all=True, append_images=frames[1:], duration=50)
    with pytest.warns(MultiFrameWarning, match=r"anim\.gif.*3 frames.*first") as rec:
        img = load_image(p)
    assert len([w for w in rec if issubclass(w.category, MultiFrameWarning)]) == 1
    assert img.shape == (6, 8, 3) and np.all(img == 0.0)  # frame 0 is black
    assert issubclass(MultiFrameWarning, UserWarning)


def test_multipage_tiff_warns(tmp_path):
    pages = [Image.new("L", (5, 4), v) for v in (10, 200)]
    p = tmp_path / "pages.tif"
    pages[0].save(p, save_all=True, append_images=pages[1:])
    with pytest.warns(MultiFrameWarning, match=r"pages\.tif.*2 frames"):
        g = load_image(p, mode="gray")
    assert np.allclose(g, 10 / 255)


def test_single_frame_no_warning(tmp_path, rgb8):
    p = _save(tmp_path / "one.gif", Image.fromarray(rgb8).convert("P"))
    q = _save(tmp_path / "one.tif", Image.fromarray(rgb8))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_image(p)
        load_image(q)


def _parts(d):
    return [f for f in os.listdir(d) if f.endswith(".part")]


def test_save_failure_names_final_path_not_temp(tmp_path, monkeypatch):
    out = tmp_path / "x.png"

    def denied(*a, dir=None, **k):
        raise PermissionError(errno.EACCES, "Permission denied", os.path.join(dir, ".x.png.abc.part"))

    import tempfile

    monkeypatch.setattr(tempfile, "mkstemp", denied)  # what the atomic writer makes its temporary file with
    with pytest.raises(ImageWriteError) as ei:
        save_image(out, np.zeros((3, 3), np.float32))
    msg = str(ei.value)
    assert "x.png" in msg and ".part" not in msg and "Permission denied" in msg
    assert ei.value.path == str(out)


def test_save_replace_failure_names_final_path(tmp_path, monkeypatch):
    out = tmp_path / "x.png"

    def denied(src, dst):
        raise PermissionError(errno.EACCES, "Permission denied", src, dst)

    monkeypatch.setattr(_io.os, "replace", denied)
    with pytest.raises(ImageWriteError, match="Permission denied") as ei:
        _io.atomic_write_bytes(out, b"data")
    assert ".part" not in str(ei.value) and "x.png" in str(ei.value)
    assert _parts(tmp_path) == [] and not out.exists()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0,
                    reason="root ignores folder permissions")
def test_save_into_read_only_folder(tmp_path):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    try:
        with pytest.raises(ImageWriteError) as ei:
            save_image(d / "x.png", np.zeros((3, 3), np.float32))
        assert "x.png" in str(ei.value) and ".part" not in str(ei.value)
    finally:
        d.chmod(0o755)


def test_save_parent_is_a_file(tmp_path):
    (tmp_path / "afile").write_bytes(b"not a folder")
    for out in (tmp_path / "afile" / "x.png", tmp_path / "afile" / "sub" / "x.png"):
        with pytest.raises(ImageWriteError, match=r"x\.png.*afile.*is not a folder"):
            save_image(out, np.zeros((3, 3), np.float32))
    assert (tmp_path / "afile").read_bytes() == b"not a folder"


def test_save_long_file_name(tmp_path):
    name = "n" * 246 + ".png"  # 250 characters, any name the OS accepts must work
    p = save_image(tmp_path / name, np.zeros((3, 3), np.float32))
    assert p.name == name and p.exists() and _parts(tmp_path) == []
    try:
        os.close(os.open(tmp_path / ("m" * 251 + ".png"), os.O_CREAT | os.O_WRONLY))
    except OSError:
        return
    os.unlink(tmp_path / ("m" * 251 + ".png"))
    assert save_image(tmp_path / ("m" * 251 + ".png"), np.zeros((2, 2), np.float32)).exists()


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_save_to_device_refused():
    with pytest.raises(ImageWriteError, match=r"/dev/full.*character device"):
        save_image("/dev/full", np.zeros((3, 3), np.float32))
    with pytest.raises(ImageWriteError, match=r"/dev/full"):
        _io.atomic_write_bytes("/dev/full", b"x")


def test_save_to_folder_or_fifo_refused(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(ImageWriteError, match=r"d\.png.*folder"):
        save_image(tmp_path / "d.png", np.zeros((3, 3), np.float32))
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "f.png")
        with pytest.raises(ImageWriteError, match=r"f\.png.*FIFO"):
            save_image(tmp_path / "f.png", np.zeros((3, 3), np.float32))
    assert _parts(tmp_path) == []


def test_save_cleans_up_on_keyboard_interrupt(tmp_path, monkeypatch):
    p = tmp_path / "keep.png"
    save_image(p, np.zeros((4, 4), np.float32))
    before = p.read_bytes()

    def interrupt(self, *a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(Image.Image, "save", interrupt)
    with pytest.raises(KeyboardInterrupt):
        save_image(p, np.ones((4, 4), np.float32))
    assert p.read_bytes() == before and _parts(tmp_path) == []


def test_temp_name_is_short(tmp_path, monkeypatch):
    seen = []
    real = _io.os.replace

    def spy(src, dst):
        seen.append(os.path.basename(src))
        return real(src, dst)

    monkeypatch.setattr(_io.os, "replace", spy)
    save_image(tmp_path / ("z" * 200 + ".png"), np.zeros((2, 2), np.float32))
    assert len(seen) == 1 and seen[0].startswith(".sk-") and seen[0].endswith(".part")
    assert len(seen[0]) < 30


def testatomic_write_bytes_protects_inputs(tmp_path):
    src = tmp_path / "in.svg"
    src.write_bytes(b"input")
    with pytest.raises(ImageWriteError, match="input"):
        _io.atomic_write_bytes(src, b"output", protect=[src])
    assert src.read_bytes() == b"input"
    assert _io.atomic_write_bytes(tmp_path / "o.svg", b"output").read_bytes() == b"output"
