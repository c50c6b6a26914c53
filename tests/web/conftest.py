"""Fixtures of the web tests: photos as file bytes, the app under the test client, and a real
uvicorn server on 127.0.0.1 (an ephemeral port) for the browser and load tests."""

from __future__ import annotations

import io
import socket
import threading
import time

import numpy as np
import pytest

pytest.importorskip("fastapi", reason="the web extra is not installed: pip install 'sketchify[web]'")


def photo_bytes(width: int, height: int, fmt: str = "JPEG") -> bytes:
    """A real photo (scikit-image's coffee, offline) resized to width x height, encoded."""
    import cv2
    from PIL import Image

    from sketchify.demo import sample_photo

    img = cv2.resize(sample_photo("coffee"), (width, height), interpolation=cv2.INTER_AREA)
    buf = io.BytesIO()
    Image.fromarray((np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8)).save(buf, fmt, quality=90)
    return buf.getvalue()


@pytest.fixture(scope="session")
def small_jpeg() -> bytes:
    return photo_bytes(160, 120)


@pytest.fixture(scope="session")
def quarter_mp_jpeg() -> bytes:
    """0.25 MP: 578 x 433 = 250,274 pixels."""
    return photo_bytes(578, 433)


@pytest.fixture(scope="module")
def client():
    from fastapi.testclient import TestClient

    from sketchify.web import Limits, create_app

    limits = Limits(max_upload_bytes=2_000_000, max_pixels=4_000_000, work_side=1024,
                    paint_strokes=64, paint_steps=50, paint_size=64, paint_render_width=96)
    with TestClient(create_app(limits=limits, max_queued=4)) as c:
        yield c


@pytest.fixture(scope="module")
def photo_id(client, small_jpeg) -> str:
    r = client.post("/api/photo?name=coffee.jpg", content=small_jpeg, headers={"content-type": "image/jpeg"})
    assert r.status_code == 200, r.text
    return r.json()["id"]


@pytest.fixture(scope="session")
def make_photo():
    """photo_bytes as a fixture: make_photo(width, height, fmt="JPEG") -> bytes."""
    return photo_bytes


@pytest.fixture(scope="session")
def wait_job():
    """wait_job(client, job_id, timeout=60) -> the job's final state."""
    return _wait_job


def _wait_job(client, job_id: str, timeout: float = 60.0) -> dict:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        st = client.get(f"/api/jobs/{job_id}").json()
        if st["state"] not in ("queued", "running"):
            return st
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} did not finish in {timeout} s: {st}")


class LiveServer:
    """uvicorn serving the app in a thread, on a socket bound to 127.0.0.1:0."""

    def __init__(self, **app_kw):
        import uvicorn

        from sketchify.web import create_app

        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(128)
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"
        config = uvicorn.Config(create_app(**app_kw), log_level="warning", access_log=False)
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True)

    def __enter__(self):
        self.thread.start()
        t0 = time.monotonic()
        while not self.server.started:
            if time.monotonic() - t0 > 20 or not self.thread.is_alive():
                raise RuntimeError("the test server did not start")
            time.sleep(0.02)
        return self

    def __exit__(self, *exc):
        self.server.should_exit = True
        self.thread.join(15)
        self.sock.close()


@pytest.fixture(scope="module")
def live_server():
    with LiveServer() as srv:
        yield srv
