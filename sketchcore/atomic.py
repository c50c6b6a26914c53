"""Atomic writes: a temporary file beside the target, fsync, rename; never over a protected
input (an output that would replace one of the inputs is refused before any work)."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from .errors import ImageWriteError

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "refuse_protected"]


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISREG(mode):
        return "a regular file"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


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


def _check_existing_target(p: Path) -> None:
    """Refuse an existing output that is not a regular file (a device, FIFO, folder...)."""
    try:
        st = os.stat(p)
    except (FileNotFoundError, NotADirectoryError):
        return
    except OSError as exc:
        raise ImageWriteError(p, exc.strerror or str(exc)) from exc
    if not stat.S_ISREG(st.st_mode):
        raise ImageWriteError(p, f"the output exists and is {_kind(st.st_mode)}, not a regular "
                                 "file; refusing to replace it")


def _prepare_parent(p: Path) -> Path:
    """The folder of ``p``, created if missing; a clear error if a parent is not a folder."""
    parent = p.parent if str(p.parent) else Path(".")
    for anc in (parent, *parent.parents):  # the nearest existing ancestor must be a folder
        try:
            st = os.stat(anc)
        except (FileNotFoundError, NotADirectoryError):
            continue
        except OSError as exc:
            raise ImageWriteError(p, f"cannot reach the folder {str(anc)!r}: "
                                     f"{exc.strerror or exc}") from exc
        if not stat.S_ISDIR(st.st_mode):
            what = "a file" if stat.S_ISREG(st.st_mode) else _kind(st.st_mode)
            raise ImageWriteError(p, f"the parent {str(anc)!r} is not a folder (it is {what})")
        break
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ImageWriteError(p, f"cannot create the folder {str(parent)!r}: "
                                 f"{exc.strerror or exc}") from exc
    return parent


def atomic_write(path, write, *, protect=()) -> Path:
    """Write a file atomically: ``write(f)`` fills a short-named temporary file beside ``path``
    (``.sk-XXXX.part``, so any name the OS accepts for ``path`` works), which is fsynced and
    renamed over ``path``. On any failure, KeyboardInterrupt included, the temporary file is
    removed and an existing ``path`` is left intact; OS errors become :class:`ImageWriteError`
    naming ``path``."""
    p = Path(path)
    refuse_protected(p, protect)
    _check_existing_target(p)
    parent = _prepare_parent(p)
    tmp = None
    try:
        try:
            fd, tmp = tempfile.mkstemp(prefix=".sk-", suffix=".part", dir=parent)
        except OSError as exc:
            raise ImageWriteError(p, f"cannot create a file in the folder {str(parent)!r}: "
                                     f"{exc.strerror or exc}") from exc
        with os.fdopen(fd, "wb") as f:
            os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs get the usual mode
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
        tmp = None
    except ImageWriteError:
        raise
    except OSError as exc:
        msg = exc.strerror or str(exc) or type(exc).__name__
        raise ImageWriteError(p, msg.replace(str(tmp), str(p)) if tmp else msg) from exc
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    return p


def atomic_write_bytes(path, data: bytes, *, protect=()) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file beside it, fsync, rename)."""
    return atomic_write(path, lambda f: f.write(data), protect=protect)


def atomic_write_text(path, text: str, *, protect=()) -> Path:
    """Write UTF-8 ``text`` (newlines as given) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"), protect=protect)
