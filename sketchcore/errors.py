"""One family of exceptions for everything a user can get wrong."""

from __future__ import annotations

__all__ = ["SketchifyError", "ImageReadError", "ImageTooLargeError", "ImageWriteError",
           "MultiFrameWarning"]


class SketchifyError(Exception):
    """Base class of every error Sketchify raises on purpose."""


class ImageReadError(SketchifyError, ValueError):
    """An input image is missing, empty, truncated, corrupt or of an unsupported kind."""

    def __init__(self, path, reason: str) -> None:
        self.path, self.reason = str(path), reason
        super().__init__(f"cannot read image {self.path!r}: {reason}")


class ImageTooLargeError(ImageReadError):
    """An input image has more pixels (or bytes) than the configured limit (decompression-bomb
    guard)."""


class ImageWriteError(SketchifyError, OSError):
    """An output could not be written (nothing partial is left behind)."""

    def __init__(self, path, reason: str) -> None:
        self.path, self.reason = str(path), reason
        super().__init__(f"cannot write {self.path!r}: {reason}")


class MultiFrameWarning(UserWarning):
    """An input file holds several frames or pages (animated GIF, multi-page TIFF); only the
    first one is used."""
