"""Errors of the web page: a status and a message a person can act on, never a traceback."""

from __future__ import annotations

import logging

from sketchcore.errors import ImageReadError, ImageTooLargeError

__all__ = ["WebError", "user_message", "LOG"]

LOG = logging.getLogger("sketchify.web")


class WebError(Exception):
    """An HTTP error with a message for the page (``{"error": message}``)."""

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status, self.message = status, message


def user_message(exc: BaseException) -> str:
    """What the page shows for ``exc``: the reason of an image error (without the private
    temporary path it was read from), the text of a ValueError, else a generic line (the
    details go to the server's log)."""
    if isinstance(exc, WebError):
        return exc.message
    if isinstance(exc, ImageReadError):
        return f"cannot read the image: {exc.reason}"
    if isinstance(exc, ImportError):
        return str(exc)
    if isinstance(exc, (ValueError, TypeError)):
        return str(exc)
    LOG.exception("unexpected error", exc_info=exc)
    return "internal error (the details are in the server's log)"


def status_of(exc: BaseException) -> int:
    if isinstance(exc, WebError):
        return exc.status
    if isinstance(exc, ImageTooLargeError):
        return 413
    if isinstance(exc, ImageReadError):
        return 415
    if isinstance(exc, ImportError):
        return 501
    if isinstance(exc, (ValueError, TypeError)):
        return 400
    return 500
