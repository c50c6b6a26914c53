"""The uploaded photos, kept in memory only (never on disk), the least recently used dropped
first. Each is kept at the server's working size, with a few smaller copies for previews."""

from __future__ import annotations

import collections
import secrets
import threading
from dataclasses import dataclass, field

import numpy as np

from ._errors import WebError

__all__ = ["Photo", "PhotoStore"]


@dataclass
class Photo:
    image: np.ndarray  # float32 RGB (H, W, 3) in [0, 1], longer side <= work_side
    name: str
    original: tuple  # (width, height) of the file
    scaled: dict = field(default_factory=dict)  # max_side -> downscaled copy

    def at(self, max_side: int | None) -> np.ndarray:
        h, w = self.image.shape[:2]
        if max_side is None or max(h, w) <= max_side:
            return self.image
        if max_side not in self.scaled:
            import cv2

            s = max_side / max(h, w)
            size = (max(1, round(w * s)), max(1, round(h * s)))
            self.scaled[max_side] = cv2.resize(self.image, size, interpolation=cv2.INTER_AREA)
            while len(self.scaled) > 4:
                self.scaled.pop(next(iter(self.scaled)))
        return self.scaled[max_side]


class PhotoStore:
    """The uploaded photos, in memory only, the least recently used dropped first."""

    def __init__(self, max_photos: int):
        self.max_photos = max_photos
        self._photos: collections.OrderedDict[str, Photo] = collections.OrderedDict()
        self._lock = threading.Lock()

    def add(self, photo: Photo) -> str:
        pid = secrets.token_urlsafe(16)
        with self._lock:
            self._photos[pid] = photo
            while len(self._photos) > self.max_photos:
                self._photos.popitem(last=False)
        return pid

    def get(self, pid) -> Photo:
        with self._lock:
            if not isinstance(pid, str) or pid not in self._photos:
                raise WebError(404, "unknown or expired photo: upload it again")
            self._photos.move_to_end(pid)
            return self._photos[pid]

    def drop(self, pid: str) -> bool:
        with self._lock:
            return self._photos.pop(pid, None) is not None
