"""The line head's trainer (gan.edges.line_trainer) and its own encoder stages (PiDiNet.add_line_stages)."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gan import PiDiNet, load_edges, predict_heads, save_edges  # noqa: E402
from gan import LineTrainConfig, export_lines, train_lines  # noqa: E402
from test_e2e import _faces  # noqa: E402


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/conftest.py


def _net():
    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4)
    net.add_tone_head(4)
    net.add_line_head(4)
    return net.eval()


def _bsds(n=2, size=64):
    rng = np.random.default_rng(1)
    out = []
    for _ in range(n):
        photo = (rng.random((size, size, 3)) * 255).astype(np.uint8)
        edge = np.zeros((size, size), np.uint8)
        edge[size // 2, :] = 1
        out.append((photo, [edge, edge]))
    return out


@pytest.mark.parametrize("n", [1, 2])
def test_fresh_line_stages_compute_what_the_shared_ones_do(n):
    net = _net()
    x = torch.rand(1, 3, 40, 52)
    with torch.no_grad():
        before = net.heads(x)
        net.add_line_stages(n)
        after = net.heads(x)
        lines_only = net.heads(x, want=("lines",))  # stops the shared encoder early
    for k in before:
        torch.testing.assert_close(after[k], before[k])
    torch.testing.assert_close(lines_only["lines"], before["lines"])
    assert len(net.line_stages) == 4 * n


def test_line_stages_change_only_the_lines_and_survive_save_and_load(tmp_path):
    net = _net()
    x = torch.rand(1, 3, 48, 48)
    with torch.no_grad():
        before = net.heads(x)
        for p in net.add_line_stages(2).parameters():
            p.add_(0.05 * torch.randn_like(p))
        after = net.heads(x)
    assert not torch.allclose(after["lines"], before["lines"])
    torch.testing.assert_close(after["boundary"], before["boundary"])
    torch.testing.assert_close(after["tone"], before["tone"])
    back, meta = load_edges(save_edges(tmp_path / "n.pt", net))  # folded on load
    assert meta["arch"]["line_stages"] == 2
    with torch.no_grad():
        again = back.heads(x)
    for k in after:
        torch.testing.assert_close(again[k], after[k], atol=1e-5, rtol=1e-4)
    with pytest.raises(ValueError, match="1 or 2"):
        net.add_line_stages(3)


def _cfg(edges, out, **kw):
    base = dict(edges=str(edges), out=str(out), steps=2, batch=2, crop=48, lr=5e-3, warmup=0,
                face_min=30.0, face_max=45.0, save_every=1, eval_every=1)
    base.update(kw)
    return LineTrainConfig(**base)


def _state(path):
    net, _ = load_edges(path, fold=False)
    return {k: v.clone() for k, v in net.state_dict().items()}


def test_train_lines_with_its_own_stages_moves_nothing_shared_and_resumes(tmp_path):
    start = save_edges(tmp_path / "start.pt", _net())
    ship = tmp_path / "ship.pt"
    train_lines(_cfg(start, tmp_path / "run", line_stages=1, steps=1), progress=False, faces=_faces(), bsds=_bsds())
    rec = train_lines(_cfg(start, tmp_path / "run", line_stages=1, steps=2, ship=str(ship)), progress=False,
                      faces=_faces(), bsds=_bsds())
    assert rec["step"] == 2 and np.isfinite(rec["loss"])
    s0, s1 = _state(start), _state(ship)
    shared = [k for k in s0 if not k.startswith(("line_head.", "line_stages."))]
    for k in shared:
        assert torch.equal(s0[k], s1[k]), f"{k} moved"
    def copied_from(k):  # line_stages.I.REST was copied from blocks.(11 + I).REST (one stage)
        _, i, rest = k.split(".", 2)
        return s0[f"blocks.{11 + int(i)}.{rest}"]

    moved = [k for k in s1 if k.startswith("line_stages.") and not torch.equal(s1[k], copied_from(k))]
    assert moved, "the line stages did not train"
    # export of the running run's checkpoint gives the same network as the ship
    out = export_lines(tmp_path / "run" / "last.pt", tmp_path / "exp.pt")
    s2 = _state(out)
    assert s2.keys() == s1.keys() and all(torch.equal(s1[k], s2[k]) for k in s1)


def test_train_lines_init_from_the_checkpoints_own_head(tmp_path):
    start = save_edges(tmp_path / "start.pt", _net())
    cfg = _cfg(start, tmp_path / "run", init="edges", width=4, steps=1, lr=1e-12, warmup=0)
    train_lines(cfg, progress=False, faces=_faces(), bsds=_bsds())
    blob = torch.load(tmp_path / "run" / "last.pt", weights_only=False)
    s0 = _state(start)
    for k, v in blob["head"].items():
        torch.testing.assert_close(v, s0["line_head." + k], atol=1e-6, rtol=0)
    with pytest.raises(ValueError, match="line head of width 8"):
        train_lines(_cfg(start, tmp_path / "run2", init="edges", width=8), progress=False, faces=_faces(),
                    bsds=_bsds())
    with pytest.raises(ValueError, match="line_stages"):
        LineTrainConfig(edges="x", out="y", line_stages=3)


def test_redraw_faces_are_small_faces_enlarged_to_the_redraw_width():
    from gan.edges.line_data import LineAugmenter

    rng_faces = np.random.default_rng(3)
    photo = (rng_faces.random((100, 80, 3)) * 255).astype(np.uint8)  # sharp noise: shrinking blurs it
    sketch = np.full((100, 80), 255, np.uint8)
    sketch[50, 10:70] = 40
    faces = [("f", photo, sketch)]
    base = dict(edges="x", out="y", crop=160, face_min=20.0, face_max=400.0, rotate=0.0)
    plain = LineAugmenter(faces, [], LineTrainConfig(**base))
    redraw = LineAugmenter(faces, [], LineTrainConfig(**base, redraw_frac=1.0, redraw_width=96.0))
    empty = lambda: (np.zeros((160, 160, 3), np.float32), np.zeros((160, 160), np.float32),  # noqa: E731
                     np.zeros((160, 160), np.float32))
    widths, rough, peaks = [], [], []
    for seed in range(12):
        p, t, v = redraw._face(*empty(), np.random.default_rng(seed))
        cols = np.flatnonzero(v.any(0))
        widths.append(cols.size)
        inside = p[v > 0]
        rough.append(np.abs(np.diff(p, axis=1))[v[:, 1:] > 0].mean())
        peaks.append(t.max())
        assert inside.min() >= 0 and inside.max() <= 1
    assert max(peaks) > 0.3  # the stroke survives as a target where it lands in the crop
    # enlarged to redraw_width / 0.6 = 160 px wide (the face is 60% of it; at most 4x), cut by the crop
    assert max(widths) >= 140 and max(widths) <= 160
    # enlarged from a small face: much smoother than the noise itself (mean step 1/3 at its own size)
    own = np.abs(np.diff(photo.astype(np.float32) / 255, axis=1)).mean()
    assert max(rough) < 0.5 * own
    # off by default: the plain augmenter draws the same numbers as before (no extra draw)
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    plain._face(*empty(), a)
    LineAugmenter(faces, [], LineTrainConfig(**base, redraw_frac=0.0))._face(*empty(), b)
    assert a.random() == b.random()


def test_score_held_apart_scores_every_subset_and_size():
    from gan.edges.line_data import score_held_apart

    net = _net()
    held = {"toy": [(n, p, s) for n, p, s in _faces(2)]}
    got = score_held_apart(net, held)
    assert set(got) == {"toy@1", "toy@0.5", "mean"}
    assert all(0 <= v <= 1 for v in got.values())
    assert got["mean"] == pytest.approx((got["toy@1"] + got["toy@0.5"]) / 2, abs=1e-4)
