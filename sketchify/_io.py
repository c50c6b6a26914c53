"""Safe image I/O: any common photo into the float32 RGB [0, 1] contract, and atomic saves."""

from __future__ import annotations

import io
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ._errors import ImageReadError, ImageTooLargeError, ImageWriteError

__all__ = ["load_image", "save_image", "DEFAULT_MAX_PIXELS", "IMAGE_EXTENSIONS", "resize_max_side"]

#: Default pixel-count limit (about 16k x 16k); larger files are refused before decoding.
DEFAULT_MAX_PIXELS = 256_000_000
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp", ".gif", ".ppm",
                    ".pgm", ".pbm", ".pnm")
_SAVE_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF",
                 ".bmp": "BMP", ".webp": "WEBP"}


def _png_bit_depth(data: bytes) -> int | None:
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 25 and data[12:16] == b"IHDR":
        return data[24]
    return None


def _composite_on_white(rgb: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    a = alpha[..., None]
    return rgb * a + (1.0 - a)


def load_image(path, *, mode: str = "rgb", max_pixels: int | None = DEFAULT_MAX_PIXELS,
               max_side: int | None = None) -> np.ndarray:
    """Load an image file into the project's array contract.

    Handles EXIF orientation, palette images, transparency (LA / RGBA / PA / palette with a
    transparent colour are composited on white paper), 16-bit PNG and TIFF, 32-bit float and
    integer gray, CMYK, 1-bit and grayscale files. The pixel count is checked from the header
    before anything is decoded.

    Args:
        path: file path.
        mode: ``"rgb"`` for (H, W, 3), ``"gray"`` for (H, W) Rec. 601 luma.
        max_pixels: refuse images with more pixels than this (None = no limit).
        max_side: if given, downscale (area filter) so that the longer side is at most this.

    Returns:
        float32 array in [0, 1].

    Raises:
        ImageReadError: missing, empty, truncated, corrupt or unsupported file.
        ImageTooLargeError: more than ``max_pixels`` pixels.
    """
    from PIL import Image, ImageOps, UnidentifiedImageError

    if mode not in ("rgb", "gray"):
        raise ValueError(f"mode must be 'rgb' or 'gray', got {mode!r}")
    p = Path(path)
    if not p.exists():
        raise ImageReadError(p, "no such file")
    if p.is_dir():
        raise ImageReadError(p, "is a directory")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ImageReadError(p, exc.strerror or str(exc)) from exc
    if not data:
        raise ImageReadError(p, "the file is empty (0 bytes)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            im = Image.open(io.BytesIO(data))
            w, h = im.size
            if w < 1 or h < 1:
                raise ImageReadError(p, f"image has no pixels ({w}x{h})")
            if max_pixels is not None and w * h > max_pixels:
                raise ImageTooLargeError(
                    p, f"{w}x{h} = {w * h:,} pixels exceeds the limit of {max_pixels:,} "
                       "(pass a larger max_pixels / --max-pixels if you trust this file)")
            im.load()
            im = ImageOps.exif_transpose(im)
    except ImageReadError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise ImageTooLargeError(p, str(exc)) from exc
    except UnidentifiedImageError as exc:
        raise ImageReadError(p, "not an image file, or a format Pillow cannot identify") from exc
    except (OSError, SyntaxError, ValueError, EOFError) as exc:
        msg = str(exc)
        if "truncated" in msg.lower():
            msg = "the file is truncated (incomplete image data)"
        raise ImageReadError(p, f"corrupt or unreadable image data: {msg}") from exc

    arr = _to_float(im, data, p)
    if arr.ndim == 2 and mode == "rgb":
        arr = np.repeat(arr[..., None], 3, axis=2)
    elif arr.ndim == 3 and mode == "gray":
        arr = arr @ np.array([0.299, 0.587, 0.114], np.float32)
    arr = np.ascontiguousarray(np.clip(arr, 0.0, 1.0), dtype=np.float32)
    if max_side is not None:
        arr = resize_max_side(arr, max_side)
    return arr


def _to_float(im, data: bytes, p: Path) -> np.ndarray:
    m = im.mode
    if m in ("RGB", "RGBA") and _png_bit_depth(data) == 16:
        import cv2

        raw = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        if raw is not None and raw.dtype == np.uint16:
            arr = raw.astype(np.float32) / 65535.0
            if arr.ndim == 3 and arr.shape[2] == 4:
                rgb = arr[..., 2::-1]
                arr = _composite_on_white(rgb, arr[..., 3])
            elif arr.ndim == 3:
                arr = arr[..., ::-1]
            # 16-bit PNGs rarely carry EXIF; Pillow's orientation was applied to `im` only
            if arr.shape[:2] == (im.size[1], im.size[0]):
                return arr
    if m == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
        m = im.mode
    if m == "PA":
        im = im.convert("RGBA")
        m = "RGBA"
    if m == "1":
        return np.asarray(im, dtype=np.float32)
    if m == "L":
        return np.asarray(im, dtype=np.float32) / 255.0
    if m == "LA":
        a = np.asarray(im, dtype=np.float32) / 255.0
        return a[..., 0] * a[..., 1] + (1.0 - a[..., 1])
    if m in ("I;16", "I;16B", "I;16L", "I;16N"):
        return np.asarray(im, dtype=np.float32) / 65535.0
    if m == "I":
        a = np.asarray(im, dtype=np.float64)
        hi = 65535.0 if a.max() <= 65535 else float(a.max())
        return (a / hi).astype(np.float32)
    if m == "F":
        a = np.asarray(im, dtype=np.float32)
        if not np.all(np.isfinite(a)):
            raise ImageReadError(p, "float image contains NaN or infinite values")
        return a if a.max() <= 1.0 else a / float(a.max())
    if m == "RGBA":
        a = np.asarray(im, dtype=np.float32) / 255.0
        return _composite_on_white(a[..., :3], a[..., 3])
    if m == "RGB":
        return np.asarray(im, dtype=np.float32) / 255.0
    if m in ("CMYK", "YCbCr", "LAB", "HSV", "RGBX", "RGBa", "La"):
        return np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0
    try:
        return np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0
    except (ValueError, OSError) as exc:
        raise ImageReadError(p, f"unsupported image mode {m!r}") from exc


def resize_max_side(image: np.ndarray, max_side: int) -> np.ndarray:
    """Downscale (area filter) so that max(H, W) <= max_side; never upscales."""
    import cv2

    if isinstance(max_side, bool) or not isinstance(max_side, (int, np.integer)) or max_side < 1:
        raise ValueError(f"max_side must be a positive integer, got {max_side!r}")
    h, w = image.shape[:2]
    s = max_side / max(h, w)
    if s >= 1:
        return image
    size = (max(1, round(w * s)), max(1, round(h * s)))
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA).astype(np.float32)


def _to_uint8(image: np.ndarray) -> np.ndarray:
    a = np.asarray(image)
    if a.dtype == np.uint8:
        return a
    if not np.issubdtype(a.dtype, np.floating):
        raise TypeError(f"image must be float in [0, 1] or uint8, got dtype {a.dtype}")
    if not np.all(np.isfinite(a)):
        raise ValueError("image contains NaN or infinite values")
    return (np.clip(a, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def refuse_protected(path, protect) -> None:
    """Raise ImageWriteError if ``path`` is one of the ``protect`` files (a run's inputs)."""
    p = Path(path)
    for q in protect:
        try:
            if p.exists() and os.path.samefile(p, q):
                raise ImageWriteError(p, "refusing to overwrite an input file")
        except FileNotFoundError:
            pass


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


def _atomic_write_bytes(path, data: bytes, *, protect=()) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file beside it, fsync, rename)."""
    p = Path(path)
    refuse_protected(p, protect)
    parent = p.parent if str(p.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return p


def save_image(path, image: np.ndarray, *, quality: int = 95, protect=()) -> Path:
    """Write an image atomically: encode to a temporary file beside ``path``, then rename.

    Args:
        path: output file; the extension picks the format (.png, .jpg, .tif, .bmp, .webp).
        image: float array in [0, 1] (or uint8), (H, W) or (H, W, 3|4).
        quality: JPEG/WebP quality 1..100.
        protect: paths that must never be overwritten (the inputs of a run).

    Returns:
        The written path.

    Raises:
        ImageWriteError: unknown extension, the path is a protected input, or the write failed.
    """
    from PIL import Image

    p = Path(path)
    fmt = _SAVE_FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ImageWriteError(p, f"unknown image extension {p.suffix!r}; use one of "
                                 + ", ".join(sorted(_SAVE_FORMATS)))
    refuse_protected(p, protect)
    a = _to_uint8(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (3, 4)):
        raise ValueError(f"image must be (H, W), (H, W, 3) or (H, W, 4), got {a.shape}")
    im = Image.fromarray(a)
    if fmt == "JPEG" and im.mode == "RGBA":
        im = im.convert("RGB")
    opts = {"quality": int(quality)} if fmt in ("JPEG", "WEBP") else {}
    parent = p.parent if str(p.parent) else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=parent)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual mode
        with os.fdopen(fd, "wb") as f:
            im.save(f, format=fmt, **opts)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise ImageWriteError(p, exc.strerror or str(exc)) from exc
        raise
    return p
