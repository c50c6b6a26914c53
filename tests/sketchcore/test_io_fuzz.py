"""Property-based fuzzing of load_image: damaged or random files give the array contract or an
ImageReadError / ImageTooLargeError, nothing else, and the input file is never modified."""

import io
import warnings

import numpy as np
import pytest
from PIL import Image

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from sketchify import ImageReadError, ImageTooLargeError, load_image  # noqa: E402

_FUZZ = settings(max_examples=400, deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])


def _encodings():
    rng = np.random.default_rng(0)
    rgb = Image.fromarray((rng.random((9, 13, 3)) * 255).astype(np.uint8))
    out = {}
    for name, im, kw in [
        ("png", rgb, {"format": "PNG"}),
        ("png16", Image.fromarray((rng.random((7, 5)) * 65535).astype(np.uint16)), {"format": "PNG"}),
        ("pngP", rgb.convert("P"), {"format": "PNG", "transparency": 0}),
        ("jpeg", rgb, {"format": "JPEG", "quality": 80}),
        ("jpeg_cmyk", rgb.convert("CMYK"), {"format": "JPEG"}),
        ("gif", rgb.convert("P"), {"format": "GIF", "save_all": True,
                                   "append_images": [rgb.rotate(90).convert("P")]}),
        ("tiff", rgb, {"format": "TIFF"}),
        ("tiff_lzw", rgb, {"format": "TIFF", "compression": "tiff_lzw"}),
        ("tiff_f", Image.fromarray(rng.random((6, 4)).astype(np.float32), "F"), {"format": "TIFF"}),
        ("webp", rgb, {"format": "WEBP", "quality": 70}),
        ("bmp", rgb, {"format": "BMP"}),
    ]:
        exif = Image.Exif()
        exif[0x0112] = 6
        if name in ("png", "jpeg", "tiff", "webp"):
            kw = {**kw, "exif": exif}
        buf = io.BytesIO()
        im.save(buf, **kw)
        out[name] = buf.getvalue()
    return out


_BASES = _encodings()


@st.composite
def damaged(draw):
    data = bytearray(_BASES[draw(st.sampled_from(sorted(_BASES)))])
    how = draw(st.sampled_from(["truncate", "flip", "overwrite", "mixed"]))
    if how in ("flip", "mixed"):
        for _ in range(draw(st.integers(1, 12))):
            i = draw(st.integers(0, len(data) - 1))
            data[i] ^= 1 << draw(st.integers(0, 7))
    if how in ("overwrite", "mixed"):
        i = draw(st.integers(0, len(data) - 1))
        data[i:i + 4] = draw(st.binary(min_size=1, max_size=4))
    if how in ("truncate", "mixed"):
        data = data[: draw(st.integers(0, len(data)))]
    return bytes(data)


def _check(tmp_path, data, mode):
    p = tmp_path / "fuzz.img"
    p.write_bytes(data)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # multi-frame and Pillow's EXIF warnings are fine
            out = load_image(p, mode=mode, max_pixels=1_000_000)
    except (ImageReadError, ImageTooLargeError) as exc:
        assert "fuzz.img" in str(exc)
    else:
        assert isinstance(out, np.ndarray) and out.dtype == np.float32
        assert out.ndim == (3 if mode == "rgb" else 2) and min(out.shape[:2]) >= 1
        if mode == "rgb":
            assert out.shape[2] == 3
        assert out.flags.c_contiguous
        assert np.all(np.isfinite(out)) and out.min() >= 0.0 and out.max() <= 1.0
    assert p.read_bytes() == data  # the input is never modified


@_FUZZ
@given(data=damaged(), mode=st.sampled_from(["rgb", "gray"]))
def test_damaged_files(tmp_path, data, mode):
    _check(tmp_path, data, mode)


@settings(_FUZZ, max_examples=150)
@given(data=st.binary(min_size=0, max_size=512))
def test_random_bytes(tmp_path, data):
    _check(tmp_path, data, "rgb")


@settings(_FUZZ, max_examples=150)
@given(magic=st.sampled_from([b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff\xe0", b"GIF89a", b"II*\x00",
                              b"MM\x00*", b"RIFF\x00\x00\x00\x00WEBPVP8 ", b"BM", b"P6\n"]),
       tail=st.binary(max_size=256))
def test_random_bytes_after_magic(tmp_path, magic, tail):
    _check(tmp_path, magic + tail, "rgb")


def test_undamaged_bases_load(tmp_path):
    for name, data in _BASES.items():
        p = tmp_path / f"ok-{name}"
        p.write_bytes(data)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert load_image(p).dtype == np.float32, name
