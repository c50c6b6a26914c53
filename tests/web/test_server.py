"""Every endpoint of `sketchify serve` through FastAPI's test client, bad inputs included: each
bad input is a 4xx with a clear JSON message, never a traceback or a 500."""

from __future__ import annotations

import io
import math
import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import re

import numpy as np
import pytest
from PIL import Image

import sketchify
from vectorize import read_svg

STATIC = Path(sketchify.__file__).parent / "web" / "static"


def png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)))


def upload(client, data: bytes, name: str | None = "photo.jpg", **kw):
    url = "/api/photo" + (f"?name={name}" if name is not None else "")
    return client.post(url, content=data, **kw)


def assert_error(r, status: int, *words: str):
    assert r.status_code == status, (r.status_code, r.text)
    msg = r.json()["error"]
    assert "Traceback" not in msg and "/tmp" not in msg, msg
    for w in words:
        assert w in msg, msg


# ---- the page and its files --------------------------------------------------------------

def test_index_and_static_files_are_served_locally(client):
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert "/static/app.js" in r.text and "/static/app.css" in r.text
    for name, kind in (("app.js", "javascript"), ("app.css", "text/css")):
        r = client.get(f"/static/{name}")
        assert r.status_code == 200 and kind in r.headers["content-type"]
    # nothing is loaded from the internet (no CDN, no web fonts)
    for f in STATIC.iterdir():
        text = f.read_text(encoding="utf-8")
        assert "http://" not in text and "https://" not in text and "//cdn" not in text, f


def test_unknown_paths_and_traversal_are_404_json(client):
    for path in ("/nope", "/static/nope.js", "/static/../_server.py", "/static/%2e%2e/_server.py",
                 "/api/jobs/nope"):
        r = client.get(path)
        assert r.status_code == 404, path
        assert "error" in r.json()


def test_info_lists_every_style_with_description_and_slider_ranges(client):
    info = client.get("/api/info").json()
    names = [s["name"] for s in info["styles"]]
    assert names == list(sketchify.STYLES)
    for s in info["styles"]:
        st = sketchify.STYLES[s["name"]]
        assert s["description"] == st.description
        keys = [p for p in s["params"] if p["key"]]
        assert 3 <= len(keys) <= 6, s["name"]
        for p in keys:
            rng = st.ranges[p["name"]]
            assert (p["kind"], p["lo"], p["hi"], p["range"]) == (rng.kind, rng.lo, rng.hi, rng.describe())
            assert p["default"] == st.params[p["name"]]
    assert "a4" in info["papers"] and info["details"] == ["low", "medium", "high"]
    assert {p["name"] for p in info["paint_styles"]} >= {"medium", "smooth", "coarse"}
    assert info["limits"]["max_upload_bytes"] == 2_000_000


def test_every_slider_names_a_parameter_of_its_style():
    from sketchify.web import KEY_PARAMS

    for style, names in KEY_PARAMS.items():
        missing = [n for n in names if n not in sketchify.STYLES[style].params]
        assert not missing, f"{style}: sliders for parameters it does not have: {missing}"


# ---- uploads -----------------------------------------------------------------------------

def test_upload_returns_an_id_and_sizes(client, small_jpeg):
    r = upload(client, small_jpeg, "my photo (1).JPG", headers={"content-type": "image/jpeg"})
    assert r.status_code == 200, r.text
    j = r.json()
    assert (j["width"], j["height"], j["work_width"], j["work_height"]) == (160, 120, 160, 120)
    assert j["name"] == "my photo (1).JPG" and len(j["id"]) >= 16


def test_large_photos_are_worked_on_downscaled(client, make_photo):
    j = upload(client, make_photo(1500, 1000)).json()
    assert (j["width"], j["height"]) == (1500, 1000)
    assert (j["work_width"], j["work_height"]) == (1024, 683)


def _big_pixels_png() -> bytes:
    buf = io.BytesIO()
    Image.new("L", (2100, 2000), 200).save(buf, "PNG")  # 4.2 MP, a few kB
    return buf.getvalue()


def _truncated_jpeg(small_jpeg):
    return small_jpeg[: len(small_jpeg) // 2]


BAD_UPLOADS = [
    ("too many bytes", lambda j: os.urandom(2_000_001), "photo.jpg", 413, ["too large"]),
    ("too many pixels", lambda j: _big_pixels_png(), "big.png", 413, ["exceeds the limit"]),
    ("not an image", lambda j: b"%PDF-1.4 this is not a photo\n" * 20, "photo.jpg", 415, ["cannot read the image"]),
    ("text", lambda j: "just some text, ünïcode".encode(), "notes.txt", 415, ["cannot read the image"]),
    ("corrupt (truncated)", _truncated_jpeg, "photo.jpg", 415, ["truncated"]),
    ("corrupt header", lambda j: j[:20] + os.urandom(200) + j[220:], "photo.jpg", 415, ["cannot read the image"]),
    ("empty", lambda j: b"", "photo.jpg", 400, ["empty"]),
    ("path in the name", lambda j: j, "../../etc/passwd", 400, ["plain file name"]),
    ("folder in the name", lambda j: j, "a%2Fb.jpg", 400, ["plain file name"]),
    ("windows path", lambda j: j, "C:%5Cphotos%5Cx.jpg", 400, ["plain file name"]),
    ("dots only", lambda j: j, "..", 400, ["plain file name"]),
    ("NUL in the name", lambda j: j, "x%00.jpg", 400, ["control characters"]),
    ("newline in the name", lambda j: j, "x%0D%0ASet-Cookie:a.jpg", 400, ["control characters"]),
    ("bidi override in the name", lambda j: j, "gpj.%E2%80%AEexe", 400, ["control characters"]),
    ("name too long", lambda j: j, "a" * 300 + ".jpg", 400, ["too long"]),
]


@pytest.mark.parametrize("what,make,name,status,words", BAD_UPLOADS, ids=[b[0] for b in BAD_UPLOADS])
def test_bad_uploads_are_4xx_with_a_message(client, small_jpeg, what, make, name, status, words):
    assert_error(upload(client, make(small_jpeg), name), status, *words)


def test_oversize_upload_without_content_length_is_cut_off(client):
    def chunks():
        for _ in range(40):
            yield b"\xff" * 100_000  # 4 MB in all, streamed (chunked)

    assert_error(client.post("/api/photo", content=chunks()), 413, "too large")


def test_multipart_form_upload_is_refused_with_a_hint(client, small_jpeg):
    r = client.post("/api/photo", files={"file": ("photo.jpg", small_jpeg, "image/jpeg")})
    assert_error(r, 415, "--data-binary")


def test_uploads_leave_nothing_in_the_temp_folder(client, small_jpeg, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    assert upload(client, small_jpeg).status_code == 200
    assert upload(client, _truncated_jpeg(small_jpeg)).status_code == 415
    assert upload(client, _big_pixels_png()).status_code == 413
    assert list(tmp_path.iterdir()) == []


def test_delete_photo(client, small_jpeg):
    pid = upload(client, small_jpeg).json()["id"]
    assert client.delete(f"/api/photo/{pid}").status_code == 200
    assert_error(client.post("/api/sketch", json={"photo": pid, "style": "ink"}), 404, "upload it again")
    assert_error(client.delete(f"/api/photo/{pid}"), 404)


# ---- previews ----------------------------------------------------------------------------

@pytest.mark.parametrize("style", list(sketchify.STYLES))
def test_sketch_preview_in_every_style(client, photo_id, style):
    r = client.post("/api/sketch", json={"photo": photo_id, "style": style, "max_side": 80})
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "image/png"
    img = png(r.content)
    assert img.shape == (60, 80) and img.dtype == np.uint8
    assert (r.headers["x-sketch-width"], r.headers["x-sketch-height"]) == ("80", "60")
    assert img.min() < 200  # some ink


def test_full_size_sketch_matches_the_api(client, photo_id, small_jpeg, tmp_path):
    r = client.post("/api/sketch", json={"photo": photo_id, "style": "ink", "params": {"phi": 60, "tau": 0.6}})
    assert r.status_code == 200
    img = png(r.content)
    assert img.shape == (120, 160)
    f = tmp_path / "p.jpg"
    f.write_bytes(small_jpeg)
    want = sketchify.sketch(str(f), style="ink", phi=60, tau=0.6).rendered
    assert np.abs(img / 255.0 - want).max() < 1 / 255 + 1e-6


BAD_SKETCH = [
    ("param out of range", {"style": "ink", "params": {"phi": -5}}, 400, ["phi", "(0, 10000]", "-5"]),
    ("param above range", {"style": "ink", "params": {"tau": 1.5}}, 400, ["tau"]),
    ("int param not int", {"style": "ink", "params": {"etf_radius": 2.5}}, 400, ["etf_radius"]),
    ("param is text", {"style": "ink", "params": {"phi": "lots"}}, 400, ["phi"]),
    ("param is bool", {"style": "ink", "params": {"phi": True}}, 400, ["phi"]),
    ("param is NaN-like", {"style": "ink", "params": {"phi": 1e400}}, 400, ["phi"]),
    ("unknown param", {"style": "ink", "params": {"sigma": 1}}, 400, ["unknown parameter", "sigma"]),
    ("params not an object", {"style": "ink", "params": [1, 2]}, 400, ["params"]),
    ("joint check", {"style": "shaded", "params": {"tone_levels": 1}}, 400, ["tone_levels"]),
    ("learned thresholds", {"style": "learned", "params": {"line_low": 0.8, "line_high": 0.5}}, 400, ["line_low"]),
    ("model path", {"style": "learned", "params": {"model": "/etc/passwd"}}, 400, ["cannot be set"]),
    ("unknown style", {"style": "watercolour"}, 400, ["style must be one of", "ink"]),
    ("max_side too small", {"style": "ink", "max_side": 2}, 400, ["max_side"]),
    ("max_side huge", {"style": "ink", "max_side": 10**9}, 400, ["max_side"]),
    ("unknown photo", {"style": "ink", "photo": "nope"}, 404, ["upload it again"]),
    ("photo not a string", {"style": "ink", "photo": {"$ne": 1}}, 404, ["upload it again"]),
]


@pytest.mark.parametrize("what,body,status,words", BAD_SKETCH, ids=[b[0] for b in BAD_SKETCH])
def test_bad_sketch_requests_are_4xx_with_a_message(client, photo_id, what, body, status, words):
    body = {"photo": photo_id, **body}
    if what == "param is NaN-like":  # JSON has no NaN; an overflowing number reads as inf
        r = client.post("/api/sketch", content=b'{"photo": "%s", "style": "ink", "params": {"phi": 1e400}}'
                        % photo_id.encode(), headers={"content-type": "application/json"})
    else:
        r = client.post("/api/sketch", json=body)
    assert_error(r, status, *words)


def test_body_that_is_not_json_or_too_large(client, photo_id):
    assert_error(client.post("/api/sketch", content=b"style=ink"), 400, "JSON")
    assert_error(client.post("/api/sketch", json=[photo_id]), 400, "JSON object")
    assert_error(client.post("/api/sketch", json={"photo": photo_id, "pad": "x" * 70_000}), 413)


# ---- SVG jobs ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def svg_job(client, photo_id, wait_job):
    r = client.post("/api/jobs/svg", json={"photo": photo_id, "style": "ink", "params": {"phi": 50}})
    assert r.status_code == 202, r.text
    st = wait_job(client, r.json()["id"])
    assert st["state"] == "done", st
    return st


def test_svg_job_gives_an_svg_with_strokes(client, svg_job):
    assert svg_job["progress"] == 1.0 and svg_job["result"]["paths"] > 5
    r = client.get(f"/api/jobs/{svg_job['id']}/svg")
    assert r.status_code == 200 and r.headers["content-type"].startswith("image/svg+xml")
    assert "content-disposition" not in r.headers
    strokes, size = read_svg(r.text)
    assert len(strokes) == svg_job["result"]["segments"] and (size["width"], size["height"]) == (160, 120)


def test_svg_download_with_paper_and_pen_width(client, svg_job):
    r = client.get(f"/api/jobs/{svg_job['id']}/svg?paper=a4&pen_mm=0.7&download=1")
    assert r.status_code == 200
    assert r.headers["content-disposition"].startswith("attachment")
    assert 'width="297mm" height="210mm"' in r.text  # landscape photo on landscape A4
    strokes, _ = read_svg(r.text)
    # 0.7 mm on paper: the drawing (160 px wide) fills 297 - 2 * 10 mm, limited by its height
    mm_per_px = min(277 / 160, 190 / 120)
    assert np.allclose(2 * strokes.radius, 0.7 / mm_per_px, rtol=0.01)


def test_svg_on_paper_has_the_cli_pen_attributes_and_black_ink_on_request(client, svg_job):
    text = client.get(f"/api/jobs/{svg_job['id']}/svg?paper=a4").text
    assert 'data-pen-width-mm="0.3"' in text  # the CLI's default pen and attributes
    black = client.get(f"/api/jobs/{svg_job['id']}/svg?paper=a4&ink=black").text
    assert set(re.findall(r'stroke="(#[0-9a-f]{6})"', black)) == {"#000000"}


def test_svg_job_draws_the_tone_as_stipples_or_one_line(client, photo_id, wait_job):
    for tone, chains in (("stipple", "many"), ("single-line", "one")):
        r = client.post("/api/jobs/svg", json={"photo": photo_id, "style": "pencil", "tone": tone})
        assert r.status_code == 202, r.text
        st = wait_job(client, r.json()["id"])
        assert st["state"] == "done", st
        text = client.get(f"/api/jobs/{st['id']}/svg?paper=a5").text
        tone_layer = text.split('id="layer3"')[1].split("</g>\n</g>")[0]
        n = tone_layer.count("<path")
        assert (n == 1) if chains == "one" else (n > 50), (tone, n)
    assert_error(client.post("/api/jobs/svg", json={"photo": photo_id, "tone": "dots"}), 400, "tone")
    assert_error(client.post("/api/jobs/svg", json={"photo": photo_id, "hatch_direction": "up"}), 400,
                 "hatch_direction")


BAD_SVG = [
    ("bad ink", "ink=red", 400, ["ink must be"]),
    ("unknown paper", "paper=b5", 400, ["paper must be"]),
    ("pen too thin", "paper=a4&pen_mm=0", 400, ["pen_mm"]),
    ("pen too wide", "paper=a4&pen_mm=50", 400, ["pen_mm"]),
    ("pen nan", "paper=a4&pen_mm=nan", 400, ["pen_mm"]),
    ("pen not a number", "paper=a4&pen_mm=thick", 422, ["pen_mm"]),
    ("pen without paper", "pen_mm=0.5", 400, ["paper size"]),
]


@pytest.mark.parametrize("what,query,status,words", BAD_SVG, ids=[b[0] for b in BAD_SVG])
def test_bad_svg_options(client, svg_job, what, query, status, words):
    assert_error(client.get(f"/api/jobs/{svg_job['id']}/svg?{query}"), status, *words)


def test_bad_svg_job_requests(client, photo_id, svg_job):
    assert_error(client.post("/api/jobs/svg", json={"photo": photo_id, "detail": "ultra"}), 400, "detail")
    assert_error(client.post("/api/jobs/svg", json={"photo": photo_id, "params": {"rho": 2}}), 400, "rho")
    assert_error(client.post("/api/jobs/svg", json={"photo": "gone"}), 404)
    assert_error(client.get("/api/jobs/unknown/svg"), 404, "unknown")
    assert_error(client.get(f"/api/jobs/{svg_job['id']}/painting.png"), 404, "not a paint job")


# ---- paint jobs --------------------------------------------------------------------------

def test_paint_job_reports_progress_and_gives_png_gif_svg(client, photo_id):
    r = client.post("/api/jobs/paint", json={"photo": photo_id, "strokes": 24, "steps": 12, "size": 32,
                                              "style": "coarse", "method": "optimize"})
    assert r.status_code == 202, r.text
    jid = r.json()["id"]
    seen = set()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:
        st = client.get(f"/api/jobs/{jid}").json()
        seen.add(st["progress"])
        if st["state"] not in ("queued", "running"):
            break
        time.sleep(0.02)
    assert st["state"] == "done", st
    assert st["result"]["strokes"] == 24 and 0 <= st["result"].get("l1", 0) < 1
    assert len({p for p in seen if p is not None and 0 < p < 1}) >= 1, seen  # a progress report
    a = png(client.get(f"/api/jobs/{jid}/painting.png").content)
    assert a.shape == (72, 96, 3)
    gif = client.get(f"/api/jobs/{jid}/process.gif")
    assert gif.headers["content-type"] == "image/gif" and Image.open(io.BytesIO(gif.content)).n_frames > 2
    svg = client.get(f"/api/jobs/{jid}/painting.svg")
    assert svg.status_code == 200 and svg.text.lstrip().startswith("<")
    assert_error(client.get(f"/api/jobs/{jid}/svg"), 404, "not a svg job")


def test_paint_job_at_the_users_width_with_a_texture(client, photo_id, wait_job):
    r = client.post("/api/jobs/paint", json={"photo": photo_id, "strokes": 16, "steps": 4, "size": 32,
                                              "width": 80, "texture": "oil"})
    assert r.status_code == 202, r.text
    st = wait_job(client, r.json()["id"])
    assert st["state"] == "done", st
    assert st["result"]["width"] == 80 and st["result"]["texture"] == "oil"
    textured = png(client.get(f"/api/jobs/{st['id']}/painting.png").content)
    assert textured.shape == (60, 80, 3)
    r = client.post("/api/jobs/paint", json={"photo": photo_id, "strokes": 16, "steps": 4, "size": 32,
                                              "width": 80})
    flat = png(client.get(f"/api/jobs/{wait_job(client, r.json()['id'])['id']}/painting.png").content)
    assert np.abs(flat.astype(float) - textured.astype(float)).mean() > 0.5  # the texture shows


BAD_PAINT = [
    ("width too small", {"width": 10}, ["width"]),
    ("width too large", {"width": 97}, ["width"]),
    ("unknown texture", {"texture": "velvet"}, ["texture"]),
    ("painter not a bool", {"painter": "yes"}, ["painter"]),
    ("no strokes", {"strokes": 0}, ["strokes", "[1, 64]"]),
    ("too many strokes", {"strokes": 65}, ["strokes"]),
    ("strokes not int", {"strokes": 2.5}, ["strokes"]),
    ("strokes text", {"strokes": "many"}, ["strokes"]),
    ("negative steps", {"steps": -1}, ["steps"]),
    ("too many steps", {"steps": 51}, ["steps"]),
    ("canvas too small", {"size": 8}, ["size"]),
    ("unknown brush", {"style": "oil"}, ["style must be one of"]),
    ("bad seed", {"seed": -3}, ["seed"]),
]


@pytest.mark.parametrize("what,body,words", BAD_PAINT, ids=[b[0] for b in BAD_PAINT])
def test_bad_paint_requests(client, photo_id, what, body, words):
    assert_error(client.post("/api/jobs/paint", json={"photo": photo_id, **body}), 400, *words)


# ---- the queue ---------------------------------------------------------------------------

def test_full_queue_is_429_and_previews_stay_responsive(client, photo_id, wait_job):
    jobs = client.app.state.jobs
    gate = threading.Event()
    held = []
    try:
        while True:  # fill the queue with jobs that wait on the gate
            try:
                held.append(jobs.submit("svg", lambda j: gate.wait(30)))
            except Exception:
                break
        assert len(held) == jobs.max_queued
        r = client.post("/api/jobs/svg", json={"photo": photo_id})
        assert_error(r, 429, "busy")
        queued = client.get(f"/api/jobs/{held[-1].id}").json()
        assert queued["state"] == "queued" and queued["queue_position"] >= 0
        r = client.post("/api/sketch", json={"photo": photo_id, "style": "xdog", "max_side": 64})
        assert r.status_code == 200
        # it did not wait behind the queue: the last queued job is still waiting (no timed bound)
        assert client.get(f"/api/jobs/{held[-1].id}").json()["state"] == "queued"
        # cancelling a queued job
        assert client.delete(f"/api/jobs/{held[-1].id}").status_code == 200
    finally:
        gate.set()
    for j in held[:-1]:
        assert wait_job(client, j.id)["state"] == "done"
    assert wait_job(client, held[-1].id)["state"] == "cancelled"
    assert_error(client.get(f"/api/jobs/{held[-1].id}/svg"), 409, "cancelled")


def test_job_queue_errors_progress_and_cancel():
    from sketchify.web._jobs import JobQueue, QueueFull

    q = JobQueue(workers=1, max_queued=2)
    gate = threading.Event()

    def slow(job):
        for i in range(100):
            job.report(i / 100, f"step {i}")
            gate.wait(0.01)
        return {"ok": True}

    a = q.submit("t", slow)
    b = q.submit("t", lambda j: 1 / 0)
    with pytest.raises(QueueFull):
        q.submit("t", slow)
    time.sleep(0.1)
    assert a.state == "running" and 0 < a.progress < 1
    q.cancel(a)
    for _ in range(200):
        if b.state not in ("queued", "running"):
            break
        time.sleep(0.02)
    assert a.state == "cancelled"
    assert b.state == "error" and "internal error" in b.error and "Traceback" not in b.error
    q.shutdown()


# ---- the command -------------------------------------------------------------------------

def test_main_bad_options_and_busy_port(capsys):
    from sketchify.web import main

    assert main(["--port", "99999"]) == 2
    assert main(["--port", "http"]) == 2
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"cannot listen on 127.0.0.1:{port}" in err
    assert main(["--help"]) == 0
    assert "--host 0.0.0.0" in capsys.readouterr().out


def test_main_serves_until_interrupted():
    import signal
    import urllib.request

    code = "import sys, sketchify.web as w; sys.exit(w.main(['--port', '0']))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).resolve().parents[2]),
                                                        os.environ.get("PYTHONPATH", "")])}
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)
    try:
        line = p.stdout.readline()
        assert line.startswith("Sketchify is serving on http://127.0.0.1:"), line + p.stderr.read()
        hint = p.stdout.readline()
        assert "--host 0.0.0.0" in hint
        url = line.split()[4]
        with urllib.request.urlopen(url + "api/info", timeout=10) as r:
            assert r.status == 200
    finally:
        p.send_signal(signal.SIGINT)
        rc = p.wait(15)
    assert rc == 0, p.stderr.read()


def test_every_slider_has_a_human_label(client):
    from sketchify._labels import PARAM_LABELS
    from sketchify.web._info import KEY_PARAMS

    info = client.get("/api/info").json()
    for st in info["styles"]:
        for p in st["params"]:
            if p["key"]:
                assert p["label"] == PARAM_LABELS[p["name"]][0] and p["meaning"], (st["name"], p["name"])
    assert all(k in PARAM_LABELS for keys in KEY_PARAMS.values() for k in keys)


def test_paint_job_coarse_to_fine_by_default(client, photo_id, wait_job):
    r = client.post("/api/jobs/paint", json={"photo": photo_id, "strokes": 60, "steps": 1, "size": 64, "width": 64})
    assert r.status_code == 202, r.text
    st = wait_job(client, r.json()["id"], timeout=120)
    assert st["state"] == "done", st
    assert st["result"]["method"] == "levels"
    assert 0 < st["result"]["strokes"] <= 60 and png(client.get(f"/api/jobs/{st['id']}/painting.png").content).shape[1] == 64
    assert_error(client.post("/api/jobs/paint", json={"photo": photo_id, "method": "fast"}), 400, "method")


def test_paint_job_from_the_painter_network(client, photo_id, wait_job):
    r = client.post("/api/jobs/paint", json={"photo": photo_id, "steps": 2, "size": 32, "width": 64,
                                              "painter": True})
    assert r.status_code == 202, r.text
    st = wait_job(client, r.json()["id"], timeout=120)
    assert st["state"] == "done", st
    assert st["result"]["strokes"] > 0 and png(client.get(f"/api/jobs/{st['id']}/painting.png").content).shape[1] == 64
