"""Safe image I/O: any common photo into the float32 RGB [0, 1] contract, and atomic saves."""

from __future__ import annotations

import io
import os
import stat
import threading
import warnings
from pathlib import Path

import numpy as np

from .atomic import _check_existing_target, _kind, atomic_write, atomic_write_bytes, atomic_write_text, refuse_protected
from .errors import ImageReadError, ImageTooLargeError, ImageWriteError, MultiFrameWarning

__all__ = ["load_image", "save_image", "DEFAULT_MAX_PIXELS", "IMAGE_EXTENSIONS", "resize_max_side",
           "input_byte_limit", "atomic_write", "atomic_write_bytes", "atomic_write_text", "refuse_protected"]

#: Default pixel-count limit (about 16k x 16k); larger files are refused before decoding.
DEFAULT_MAX_PIXELS = 256_000_000
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp", ".gif", ".ppm",
                    ".pgm", ".pbm", ".pnm")
_SAVE_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF",
                 ".bmp": "BMP", ".webp": "WEBP"}
#: The widest pixel any decoder here reads (uncompressed RGBA float32 TIFF: 16 bytes) ...
_MAX_BYTES_PER_PIXEL = 16
#: ... plus room for metadata that does not scale with the pixels (EXIF, ICC, XMP, thumbnails).
_BYTE_SLACK = 16 * 2**20
#: Pillow's bomb limit is a module global; it is set to our limit only while we hold this lock.
_PILLOW_LIMIT_LOCK = threading.RLock()


def _check_positive(name: str, value, *, optional: bool = True):
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        allowed = "None or a positive integer" if optional else "a positive integer"
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return int(value)


def input_byte_limit(max_pixels: int | None) -> int | None:
    """The largest file size (bytes) an image within ``max_pixels`` can legitimately have.

    No format stores more than 16 bytes a pixel (uncompressed RGBA float32), plus 16 MiB of
    metadata; a bigger file is refused before it is opened. ``None`` means no limit.
    """
    if max_pixels is None:
        return None
    return int(max_pixels) * _MAX_BYTES_PER_PIXEL + _BYTE_SLACK


def _read_input(p: Path, max_pixels: int | None, hint: str = "pass a larger max_pixels / --max-pixels if "
                                                             "you trust this file") -> bytes:
    """The bytes of a regular file, refusing devices, FIFOs, sockets and oversized files
    before they are opened (so ``/dev/zero`` is not read and a FIFO cannot block)."""
    try:
        st = os.stat(p)
    except (FileNotFoundError, NotADirectoryError):
        raise ImageReadError(p, "no such file") from None
    except OSError as exc:
        raise ImageReadError(p, exc.strerror or str(exc)) from exc
    if stat.S_ISDIR(st.st_mode):
        raise ImageReadError(p, "is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise ImageReadError(p, f"is {_kind(st.st_mode)}, not a regular file; "
                                "only regular image files are read")
    limit = input_byte_limit(max_pixels)
    if limit is not None and st.st_size > limit:
        raise ImageTooLargeError(
            p, f"the file has {st.st_size:,} bytes, more than an image within the limit of "
               f"{max_pixels:,} pixels can need ({limit:,} bytes); {hint}")
    # O_NONBLOCK: should the path have been swapped for a FIFO since stat(), open() cannot hang
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(p, flags)
    except OSError as exc:
        raise ImageReadError(p, exc.strerror or str(exc)) from exc
    try:
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode):
                raise ImageReadError(p, f"is {_kind(st.st_mode)}, not a regular file; "
                                        "only regular image files are read")
            data = f.read(-1 if limit is None else limit + 1)
    except OSError as exc:
        raise ImageReadError(p, exc.strerror or str(exc)) from exc
    if limit is not None and len(data) > limit:
        raise ImageTooLargeError(p, f"the file grew beyond {limit:,} bytes while being read")
    if not data:
        raise ImageReadError(p, "the file is empty (0 bytes)")
    return data


class _pillow_limit:
    """Make ``max_pixels`` Pillow's decompression-bomb limit for the duration of one load.

    Pillow checks its module-global ``Image.MAX_IMAGE_PIXELS`` (about 89 Mpx by default) in
    ``open`` and again for GIF frames and TIFF tiles; without this, photos between 89 Mpx and
    our documented 256 Mpx default would be refused, and ``max_pixels`` could not raise it.
    While the header is read the limit is off (our own check follows, with our message);
    :meth:`arm` then sets it to ``max_pixels`` for decoding.
    """

    def __init__(self, max_pixels: int | None) -> None:
        self.max_pixels = max_pixels

    def __enter__(self):
        from PIL import Image

        _PILLOW_LIMIT_LOCK.acquire()
        self.saved = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = None
        self.warnings = warnings.catch_warnings()
        self.warnings.__enter__()
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        return self

    def arm(self) -> None:
        from PIL import Image

        Image.MAX_IMAGE_PIXELS = self.max_pixels

    def __exit__(self, *exc) -> None:
        from PIL import Image

        try:
            self.warnings.__exit__(*exc)
            Image.MAX_IMAGE_PIXELS = self.saved
        finally:
            _PILLOW_LIMIT_LOCK.release()


def _frame_count(im) -> int:
    try:
        n = int(getattr(im, "n_frames", 1))
    except Exception:  # a damaged later frame: the first one may still be fine
        n = 1
    if im.tell() != 0:
        im.seek(0)
    return n


def _orientation(im) -> int:
    """EXIF (or XMP) orientation 1..8 of an opened image; 1 when absent or unreadable."""
    try:
        o = im.getexif().get(0x0112, 1)
    except Exception:  # corrupt EXIF never stops a photo from loading
        return 1
    return o if isinstance(o, int) and 1 <= o <= 8 else 1


def _apply_orientation(a: np.ndarray, o: int) -> np.ndarray:
    """Apply EXIF orientation ``o`` to an (H, W[, C]) array, as ``ImageOps.exif_transpose``."""
    if o == 2:
        return a[:, ::-1]
    if o == 3:
        return a[::-1, ::-1]
    if o == 4:
        return a[::-1]
    if o == 5:
        return a.swapaxes(0, 1)
    if o == 6:
        return np.rot90(a, -1)
    if o == 7:
        return a[::-1, ::-1].swapaxes(0, 1)
    if o == 8:
        return np.rot90(a, 1)
    return a


def _png_bit_depth(data: bytes) -> int | None:
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 25 and data[12:16] == b"IHDR":
        return data[24]
    return None


def _composite_on_white(rgb: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    a = alpha[..., None]
    return rgb * a + (1.0 - a)


def _corrupt(p: Path, exc: BaseException) -> ImageReadError:
    msg = str(exc) or type(exc).__name__
    if "truncated" in msg.lower():
        msg = "the file is truncated (incomplete image data)"
    return ImageReadError(p, f"corrupt or unreadable image data: {msg}")


#: what lifts the pixel limit of :func:`load_image`, unless the caller names its own
PIXEL_LIMIT_HINT = "pass a larger max_pixels / --max-pixels if you trust this file"
#: what lowers the memory :func:`load_image` and the stage after it need
MEMORY_HINT = "lower it with --max-side N (CLI) / max_side=N (Python)"


def _reduce_for(im, max_side: int | None, data: bytes):
    """Pillow's box reduction of a decoded image by the largest integer factor that keeps its
    longer side at least ``max_side`` (the area resize after it does the rest), so a photo
    asked for at a small size is never converted to float32 at its full size. Unchanged when
    the factor is below 2, for 16-bit PNGs (read by OpenCV) and for modes Pillow cannot
    reduce."""
    if max_side is None:
        return im
    f = max(im.size) // max_side
    if f < 2 or (im.mode in ("RGB", "RGBA") and _png_bit_depth(data) == 16):
        return im
    if im.mode == "1":
        im = im.convert("L")
    elif im.mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
    elif im.mode == "PA":
        im = im.convert("RGBA")
    try:
        return im.reduce(f)
    except (ValueError, NotImplementedError):  # a mode Pillow cannot reduce
        return im


def _out_size(w: int, h: int, max_side: int | None) -> tuple[int, int]:
    """(width, height) after :func:`resize_max_side` to ``max_side``."""
    if max_side is None or max(w, h) <= max_side:
        return w, h
    s = max_side / max(w, h)
    return max(1, round(w * s)), max(1, round(h * s))


def _check_load_memory(p: Path, im, data: bytes, mode: str, max_side, stage, hint) -> None:
    """Refuse, from the header, a decode (and the ``stage`` after it) that cannot fit in the
    memory the machine can give (:mod:`sketchcore.memory`)."""
    from .memory import check_memory, decode_bytes, estimate_bytes

    w, h = im.size
    f = max(w, h) // max_side if max_side is not None else 1
    cw, ch = (-(-w // f), -(-h // f)) if f >= 2 else (w, h)
    need = decode_bytes(w, h, mode=im.mode, out_width=cw, out_height=ch, file_bytes=len(data),
                        rgb=mode == "rgb")
    ow, oh = _out_size(w, h, max_side)
    what = f"decoding {w}x{h}" + (f" to {ow}x{oh}" if (ow, oh) != (w, h) else "")
    if stage is not None:
        need += estimate_bytes(stage, ow * oh)
        what += f" and the {stage!r} stage at {ow}x{oh}"
    check_memory(need, what=what, path=p, hint=hint or MEMORY_HINT)


def load_image(path, *, mode: str = "rgb", max_pixels: int | None = DEFAULT_MAX_PIXELS,
               max_side: int | None = None, stage: str | None = None, limit_hint: str | None = None,
               memory_hint: str | None = None) -> np.ndarray:
    """Load an image file into the project's array contract.

    Handles EXIF orientation (for every pixel format, 16-bit and float included), palette
    images, transparency (LA / RGBA / PA / palette with a transparent colour are composited on
    white paper), 16-bit PNG and TIFF, 32-bit float and integer gray, CMYK, 1-bit and grayscale
    files. Only regular files are read (devices, FIFOs and sockets are refused before they are
    opened), files larger than any image within ``max_pixels`` could be are refused unread, and
    from the header, before anything is decoded, the memory the decode (and ``stage``) will
    need is checked against what the machine can give (:mod:`sketchcore.memory`), then the
    pixel count; ``max_pixels`` is the only pixel limit (Pillow's own, smaller, default limit
    does not apply). With ``max_side`` the decoded image is box-reduced by an integer factor
    before it becomes float32, so a small working size also keeps the decode small. Of an animated
    GIF / PNG or a multi-page TIFF only the first frame is used, with a
    :class:`~sketchify.MultiFrameWarning`.

    Args:
        path: file path.
        mode: ``"rgb"`` for (H, W, 3), ``"gray"`` for (H, W) Rec. 601 luma.
        max_pixels: refuse images with more pixels than this (a positive int, or None = no
            limit).
        max_side: if given (a positive int), downscale (area filter) so that the longer side is
            at most this.
        stage: a row of :data:`sketchcore.memory.MEMORY_MODEL` (a style name, ``"trace"``)
            whose working memory at the size after ``max_side`` is counted with the decode's.
        limit_hint: what lifts ``max_pixels`` where the caller is not the CLI (default
            :data:`PIXEL_LIMIT_HINT`); memory_hint: what lowers the memory (default
            :data:`MEMORY_HINT`).

    Returns:
        float32 array in [0, 1].

    Raises:
        ImageReadError: missing, empty, truncated, corrupt, unsupported or not a regular file.
        ImageTooLargeError: more than ``max_pixels`` pixels, or a file too big for that limit.
        MemoryLimitError: (an ImageTooLargeError) the decode and ``stage`` would need more
            memory than is available; nothing big was allocated.
        ValueError: a bad ``mode``, ``max_pixels`` or ``max_side``.

    Example:
        >>> img = load_image("photo.jpg", max_side=1024)  # doctest: +SKIP
    """
    _check_load_args(mode, stage)
    max_pixels = _check_positive("max_pixels", max_pixels)
    max_side = _check_positive("max_side", max_side)
    limit_hint = limit_hint or PIXEL_LIMIT_HINT
    p = Path(path)
    data = _read_input(p, max_pixels, limit_hint)
    arr, orientation, full, reduced, n_frames, fmt = _decode(p, data, mode, max_pixels, max_side, stage,
                                                             limit_hint, memory_hint)
    if n_frames > 1 and fmt != "MPO":  # MPO: a camera JPEG with preview / depth images
        warnings.warn(f"{str(p)!r} has {n_frames} frames (pages); only the first one is used",
                      MultiFrameWarning, stacklevel=2)
    arr = _in_contract(_apply_orientation(arr, orientation), mode)
    if max_side is not None and reduced != full:  # reduced: area resize to the full image's size
        import cv2

        fw, fh = full if orientation < 5 else full[::-1]
        size = _out_size(fw, fh, max_side)
        if size != (arr.shape[1], arr.shape[0]):
            arr = cv2.resize(arr, size, interpolation=cv2.INTER_AREA).astype(np.float32, copy=False)
    elif max_side is not None:
        arr = resize_max_side(arr, max_side)
    return arr


def _check_load_args(mode, stage) -> None:
    if mode not in ("rgb", "gray"):
        raise ValueError(f"mode must be 'rgb' or 'gray', got {mode!r}")
    if stage is not None:
        from .memory import MEMORY_MODEL

        if stage not in MEMORY_MODEL:
            raise ValueError(f"stage must be None or one of {', '.join(map(repr, MEMORY_MODEL))}, got {stage!r}")


def _decode(p: Path, data: bytes, mode, max_pixels, max_side, stage, limit_hint, memory_hint):
    """Decode the first frame of ``data`` within the pixel and memory limits (checked from the
    header first), reduced for ``max_side`` while decoding. Returns (float array, EXIF
    orientation, full size, decoded size, frame count, format); every decoder failure is an
    :class:`ImageReadError` or :class:`ImageTooLargeError` naming ``p``."""
    from PIL import Image, UnidentifiedImageError

    try:
        with _pillow_limit(max_pixels) as limit:
            im = Image.open(io.BytesIO(data))
            w, h = im.size
            if w < 1 or h < 1:
                raise ImageReadError(p, f"image has no pixels ({w}x{h})")
            _check_load_memory(p, im, data, mode, max_side, stage, memory_hint)
            if max_pixels is not None and w * h > max_pixels:
                raise ImageTooLargeError(
                    p, f"{w}x{h} = {w * h:,} pixels exceeds the limit of {max_pixels:,} ({limit_hint})")
            limit.arm()
            n_frames = _frame_count(im)
            im.load()
            orientation = _orientation(im)
            full = im.size
            im = _reduce_for(im, max_side, data)
        return _to_float(im, data, p), orientation, full, im.size, n_frames, im.format
    except ImageReadError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        lim = "Pillow's" if max_pixels is None else f"{max_pixels:,}"
        raise ImageTooLargeError(p, f"a frame or tile exceeds the limit of {lim} pixels "
                                    f"({limit_hint}): {exc}") from exc
    except UnidentifiedImageError as exc:
        raise ImageReadError(p, "not an image file, or a format Pillow cannot identify") from exc
    except MemoryError:
        raise
    except Exception as exc:  # any decoder failure on untrusted bytes is a bad file
        raise _corrupt(p, exc) from exc


def _in_contract(arr: np.ndarray, mode: str) -> np.ndarray:
    """float32 in [0, 1], (H, W, 3) for ``"rgb"`` or (H, W) for ``"gray"``, C-contiguous."""
    if arr.ndim == 2 and mode == "rgb":
        arr = np.repeat(arr[..., None], 3, axis=2)
    elif arr.ndim == 3 and mode == "gray":
        arr = arr @ np.array([0.299, 0.587, 0.114], np.float32)
    arr = np.ascontiguousarray(arr, dtype=np.float32)
    if arr.flags.writeable and arr.base is None:  # our own array: clip in place, no second copy
        np.clip(arr, 0.0, 1.0, out=arr)
    else:
        arr = np.clip(arr, 0.0, 1.0)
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
        a = np.array(im, dtype=np.float32)
        a /= 255.0  # in place: one float32 copy, not two
        return a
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
        a = np.array(im, dtype=np.float32)
        a /= 255.0
        return a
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
        ImageWriteError: unknown extension, the path is a protected input or not a regular
            file, its parent is not a folder, or the write failed (the message names ``path``).
    """
    from PIL import Image

    p = Path(path)
    refuse_protected(p, protect)
    _check_existing_target(p)
    fmt = _SAVE_FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ImageWriteError(p, f"unknown image extension {p.suffix!r}; use one of "
                                 + ", ".join(sorted(_SAVE_FORMATS)))
    a = _to_uint8(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (3, 4)):
        raise ValueError(f"image must be (H, W), (H, W, 3) or (H, W, 4), got {a.shape}")
    im = Image.fromarray(a)
    if fmt == "JPEG" and im.mode == "RGBA":
        im = im.convert("RGB")
    opts = {"quality": int(quality)} if fmt in ("JPEG", "WEBP") else {}
    return atomic_write(p, lambda f: im.save(f, format=fmt, **opts), protect=protect)
