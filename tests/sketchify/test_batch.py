"""sketchify batch on Dask: a LocalCluster of 2 processes, resume, a killed worker, parameters,
names, a corrupt input, the time limit, and --scheduler against a scheduler on 127.0.0.1."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

import sketchify  # noqa: E402
from sketchcore.io import save_image  # noqa: E402
from sketchify._batch import BATCH_DIR, BatchUsageError, _sha256_file, plan_outputs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _photos(folder: Path, n: int, side: int = 96, seed: int = 0) -> list[Path]:
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        yy, xx = np.mgrid[:side, :side]
        img = np.stack([(np.sin(xx / (3 + i)) + 1) / 2, (np.cos(yy / (4 + i)) + 1) / 2,
                        rng.uniform(0, 1, (side, side))], -1) * 0.8 + 0.1
        p = folder / f"p{i:03d}.png"
        save_image(p, img.astype(np.float32))
        out.append(p)
    return out


def _rows(out: Path) -> dict:
    db = sqlite3.connect(out / BATCH_DIR / "manifest.sqlite")
    try:
        return {k: (st, json.loads(files), err) for k, st, files, err in
                db.execute("SELECT key, status, files, error FROM outputs")}
    finally:
        db.close()


def _valid(out: Path) -> None:
    """Every done output exists once, with its recorded hash; no temporary files are left."""
    for key, (st, files, _) in _rows(out).items():
        if st == "done":
            for rel, sha in files.items():
                assert _sha256_file(out / rel) == sha, rel
    assert not list(out.rglob(".sk-*.part"))


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           host="127.0.0.1", silence_logs=40)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_names_keep_every_input_and_refuse_collisions(tmp_path):
    a = tmp_path / "in"
    (a / "sub").mkdir(parents=True)
    for name in ("a.png", "a.jpg", "sub/a.png"):
        (a / name).write_bytes(b"x")
    got = dict((f.relative_to(a).as_posix(), rel) for f, rel in plan_outputs([a], tmp_path / "out"))
    assert got == {"a.jpg": "a_jpg.png", "a.png": "a_png.png", "sub/a.png": "sub/a_png.png"}
    # several inputs: each folder under its own name; files at the top
    b = tmp_path / "other"
    b.mkdir()
    (b / "a.png").write_bytes(b"x")
    rels = [rel for _, rel in plan_outputs([a, b, a / "a.png"], tmp_path / "out", kind="svg")]
    assert "in/a_png.svg" in rels and "other/a_png.svg" in rels and "a_png.svg" in rels
    # still the same name (case-insensitively): refused before any work
    (b / "A.png").write_bytes(b"x")
    (b / "A_png.png").write_bytes(b"x")
    with pytest.raises(BatchUsageError, match="would both write"):
        plan_outputs([b / "a.png", b / "A.png"], tmp_path / "out")
    with pytest.raises(BatchUsageError, match="one of the inputs"):
        plan_outputs([b / "A.png", b / "A_png.png"], b)  # A.png -> b/A_png.png, which is an input
    # an output folder inside the input folder is not read as input on a rerun
    (a / "out").mkdir()
    (a / "out" / "a_png.png").write_bytes(b"x")
    assert all("out" not in f.relative_to(a).parts for f, _ in plan_outputs([a], a / "out"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(BatchUsageError, match="no images"):
        plan_outputs([tmp_path / "empty"], tmp_path / "out")


def test_a_batch_on_two_processes_with_a_corrupt_input(tmp_path, client):
    photos = _photos(tmp_path / "in", 6)
    (tmp_path / "in" / "bad.jpg").write_bytes(b"\xff\xd8\xff\xe0 not a jpeg")
    before = {p: p.read_bytes() for p in (tmp_path / "in").iterdir()}
    out = tmp_path / "out"
    rep = sketchify.batch([tmp_path / "in"], out, style="ink", client=client, progress=False)
    assert rep.done == 6 and rep.total == 7 and rep.workers == 2
    assert [(f.name, "cannot read" in msg) for f, msg in rep.failed] == [("bad.jpg", True)]
    assert sorted(p.name for p in out.glob("*.png")) == sorted(f"{p.stem}_png.png" for p in photos)
    _valid(out)
    assert {p: p.read_bytes() for p in (tmp_path / "in").iterdir()} == before  # inputs untouched
    # the tasks ran in the worker processes, not here
    pids = {json.loads(line)["pid"] for line in (out / BATCH_DIR / "attempts.jsonl").read_text().splitlines()}
    assert os.getpid() not in pids and len(pids) >= 1
    # rerun: nothing redone but the failed input
    rep2 = sketchify.batch([tmp_path / "in"], out, style="ink", client=client, progress=False)
    assert (rep2.done, rep2.skipped, len(rep2.failed), rep2.redone) == (0, 6, 1, {"failed before": 1})


def test_rerun_redoes_missing_corrupt_and_other_parameters(tmp_path, client):
    _photos(tmp_path / "in", 5)
    out = tmp_path / "out"
    sketchify.batch([tmp_path / "in"], out, style="ink", client=client, progress=False)
    (out / "p000_png.png").unlink()
    (out / "p001_png.png").write_bytes(b"broken")
    rep = sketchify.batch([tmp_path / "in"], out, style="ink", client=client, progress=False)
    assert rep.redone == {"output missing": 1, "output corrupt": 1} and (rep.done, rep.skipped) == (2, 3)
    _valid(out)
    # other parameters: the manifest does not accept the old outputs
    rep = sketchify.batch([tmp_path / "in"], out, style="ink", overrides={"sigma_c": 1.5}, client=client,
                          progress=False)
    assert rep.redone == {"other parameters": 5} and rep.done == 5
    rows = _rows(out)
    assert all(st == "done" for st, _, _ in rows.values()) and len(rows) == 5
    # a changed input is redone too
    _photos(tmp_path / "in", 1, seed=9)
    rep = sketchify.batch([tmp_path / "in"], out, style="ink", overrides={"sigma_c": 1.5}, client=client,
                          progress=False)
    assert rep.redone == {"input changed": 1} and (rep.done, rep.skipped) == (1, 4)


def test_a_killed_worker_does_not_stop_the_job(tmp_path, client):
    _photos(tmp_path / "in", 16, side=320)
    out = tmp_path / "out"
    result = {}

    def run():
        result["rep"] = sketchify.batch([tmp_path / "in"], out, style="pencil", client=client, progress=False)

    t = threading.Thread(target=run)
    t.start()
    attempts = out / BATCH_DIR / "attempts.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline and not (attempts.exists() and len(attempts.read_text().splitlines()) >= 4):
        time.sleep(0.05)
    victim = sorted(client.run(os.getpid).values())[0]
    os.kill(victim, signal.SIGKILL)  # a worker process, mid-task
    t.join(300)
    assert not t.is_alive()
    rep = result["rep"]
    assert rep.failed == [] and rep.done == 16
    assert rep.retried >= 1  # the task it was running started again on a worker
    assert len(list(out.glob("*.png"))) == 16
    _valid(out)
    client.wait_for_workers(2, timeout=300)  # the nanny restarted it (a deadline, not a speed check)


def test_a_photo_over_the_time_limit_fails_alone(tmp_path, client):
    _photos(tmp_path / "in", 2)
    big = tmp_path / "in" / "zbig.png"  # ~10 s of pencil here; the small ones well under a second
    save_image(big, np.random.default_rng(0).uniform(0, 1, (3000, 3000, 3)).astype(np.float32))
    # no wall-clock bound here: on a loaded machine the worker's restart alone took over 60 s
    # (2026-12-18); the report below is what shows the limit worked.
    # CI once failed here: the LocalCluster gives up a worker that has not re-registered within
    # `lost-worker-timeout` (15 s) and closes its nanny, so the cluster ran one worker short. The batch
    # lengthens that grace while it runs; a cluster told to forget lost workers at once shows it does.
    import dask

    with dask.config.set({"distributed.deploy.lost-worker-timeout": "0.05s"}):
        rep = sketchify.batch([tmp_path / "in"], tmp_path / "out", style="pencil", client=client, progress=False,
                              task_timeout=3.0)
    assert [(f.name, "time limit" in msg) for f, msg in rep.failed] == [("zbig.png", True)] and rep.done == 2
    _valid(tmp_path / "out")
    client.wait_for_workers(2, timeout=300)  # a deadline for a loaded machine, not a speed check


def _cli(args, **kw):
    return subprocess.run([sys.executable, "-m", "sketchify", "batch", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, **kw)


def test_the_scheduler_path_and_the_exit_status(tmp_path, client):
    _photos(tmp_path / "in", 3)
    (tmp_path / "in" / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    addr = client.scheduler.address
    assert addr.startswith("tcp://127.0.0.1:")
    r = _cli([tmp_path / "in", "-o", tmp_path / "out", "--scheduler", addr, "--svg", "-q"], timeout=300)
    assert r.returncode == 1, r.stderr
    assert "bad.png" in r.stderr and "Traceback" not in r.stderr
    assert sorted(p.name for p in (tmp_path / "out").glob("*.svg")) == ["p000_png.svg", "p001_png.svg", "p002_png.svg"]
    assert (tmp_path / "out" / "p000_png.svg").read_text().startswith("<?xml")
    # nonsense options: exit 2 with the reason, nothing written
    for bad, word in ((["--workers", "0"], "--workers"), (["--retries", "-1"], "--retries"),
                      (["--memory-limit", "lots"], "--memory-limit"), (["--task-timeout", "0"], "--task-timeout"),
                      (["--scheduler", addr, "--workers", "2"], "--workers")):
        r = _cli([tmp_path / "in", "-o", tmp_path / "never", *bad], timeout=120)
        assert r.returncode == 2 and word in r.stderr and not (tmp_path / "never").exists(), (bad, r.stderr)


def test_resume_after_an_interrupt(tmp_path):
    n = 30  # ~0.15 s each: seconds of work left when the interrupt comes, even on a loaded machine
    _photos(tmp_path / "in", n, side=400)
    out = tmp_path / "out"
    args = [tmp_path / "in", "-o", out, "--workers", "1", "-s", "pencil", "-q"]
    p = subprocess.Popen([sys.executable, "-m", "sketchify", "batch", *map(str, args)], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 180
    while time.time() < deadline and len(list(out.glob("*.png"))) < 3:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "already in use" not in err, err
    n_before = len(list(out.glob("*.png")))
    assert 3 <= n_before < n
    _valid(out)
    r = _cli(args, timeout=300)
    assert r.returncode == 0, r.stderr
    done_now = len(_rows(out))
    assert done_now == n and len(list(out.glob("*.png"))) == n
    # -q hides the progress bar, not the result (a photo written as the interrupt came may not
    # be in the manifest yet: it is redone, not skipped)
    import re

    m = re.search(r"(\d+) done, (\d+) skipped \(already done\), 0 failed of (\d+)", r.stdout)
    assert m, r.stdout
    done, skipped, total = map(int, m.groups())
    assert total == n and done + skipped == n and 1 <= skipped <= n_before, r.stdout
    _valid(out)
    lines = (out / BATCH_DIR / "attempts.jsonl").read_text().splitlines()
    # every photo written before the interrupt was recorded and not redone
    assert len({json.loads(x)["key"] for x in lines}) == n
    assert len(lines) <= n + 2  # at most the tasks in flight at the interrupt ran twice


def test_the_parameters_include_the_model_files_bytes(tmp_path):
    pytest.importorskip("torch")
    from gan import PiDiNet, save_edges
    from sketchify._batch import _params, _params_hash

    shipped = _params("svg", "learned", "png", {}, None, 10**8, {}, {}, {})
    assert set(shipped["model_sha256"]) == {"model", "edges"}  # the shipped weights count too
    f = tmp_path / "edges.pt"
    save_edges(f, PiDiNet(width=4, dil=4))
    a = _params_hash(_params("sketch", "learned", "png", {"edges": str(f)}, None, 10**8, {}, {}, {}))
    import torch

    torch.manual_seed(1)
    save_edges(f, PiDiNet(width=4, dil=4))  # same path, other weights
    b = _params_hash(_params("sketch", "learned", "png", {"edges": str(f)}, None, 10**8, {}, {}, {}))
    assert a != b


def test_ctrl_c_to_the_process_group_prints_no_worker_traceback(tmp_path):
    """A terminal's Ctrl-C goes to the whole process group, the Dask worker processes included:
    only the driver may react (one line, exit status 130), and the workers print nothing."""
    n = 40  # seconds of work on 2 workers, so the interrupt comes mid-batch even on a loaded host
    _photos(tmp_path / "in", n, side=400)
    out = tmp_path / "out"
    args = [tmp_path / "in", "-o", out, "--workers", "2", "-s", "pencil", "-q"]
    p = subprocess.Popen([sys.executable, "-m", "sketchify", "batch", *map(str, args)], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.time() + 300  # a deadline for a loaded machine, not a speed check
        while time.time() < deadline and p.poll() is None and len(list(out.glob("*.png"))) < 2:
            time.sleep(0.1)
        assert p.poll() is None, p.communicate()[1]
        os.killpg(p.pid, signal.SIGINT)  # as a terminal sends it: to every process of the group
        _, err = p.communicate(timeout=300)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == 130, err
    assert "interrupted" in err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err and "CancelledError" not in err, err
    _valid(out)


def test_the_summary_of_a_batch_with_nothing_left_to_do(tmp_path):
    from sketchify._batch import BatchReport

    idle = BatchReport(out=tmp_path, total=4, skipped=4, seconds=0.01).summary()
    assert "0 done, 4 skipped (already done), 0 failed of 4" in idle
    assert "worker" not in idle and "nothing to do" in idle
    busy = BatchReport(out=tmp_path, total=4, done=3, skipped=1, seconds=2.0, workers=2).summary()
    assert "1.50 photos/s on 2 worker(s)" in busy


def test_a_long_batch_says_how_long_it_will_take():
    from sketchify._batch import ESTIMATE_NOTE_SECONDS, eta_note

    note = eta_note(done=2, task_seconds=6.0, left=40, slots=2)  # 3 s a photo, 2 at a time: 60 s
    assert note == "note: about 60 s left for 40 photo(s) (at the pace of 2 photo(s) on 2 worker thread(s))"
    assert eta_note(done=2, task_seconds=0.2, left=40, slots=2) is None  # 2 s: not worth a note
    assert eta_note(done=0, task_seconds=0.0, left=40, slots=2) is None
    assert eta_note(done=4, task_seconds=4.0, left=0, slots=2) is None
    assert ESTIMATE_NOTE_SECONDS == 10.0
