"""End-to-end fine-tuning of the line head through the soft SDF rasterizer (gan.edges.e2e_trainer)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("nlopt")

from gan import CheckpointError, E2ETrainConfig, PiDiNet, export_lines_e2e, load_edges, save_edges, train_lines_e2e  # noqa: E402


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/conftest.py


def _faces(n=3, h=80, w=64):
    """Tiny synthetic face/sketch pairs: a light face with dark eyes, mouth and outline, and a
    sketch of the same features as dark pencil lines on paper."""
    import cv2

    rng = np.random.default_rng(0)
    out = []
    for k in range(n):
        photo = np.full((h, w, 3), 200, np.uint8)
        sketch = np.full((h, w), 245, np.uint8)
        cx, cy = w // 2 + int(rng.integers(-3, 4)), h // 2 + int(rng.integers(-3, 4))
        cv2.ellipse(photo, (cx, cy), (20, 28), 0, 0, 360, (150, 120, 110), -1)
        cv2.ellipse(sketch, (cx, cy), (20, 28), 0, 0, 360, 60, 2)
        for ex in (cx - 8, cx + 8):
            cv2.circle(photo, (ex, cy - 6), 3, (30, 30, 30), -1)
            cv2.circle(sketch, (ex, cy - 6), 3, 40, 1)
        cv2.line(photo, (cx - 7, cy + 12), (cx + 7, cy + 12), (60, 20, 20), 2)
        cv2.line(sketch, (cx - 7, cy + 12), (cx + 7, cy + 12), 50, 1)
        out.append((f"toy{k}", photo, sketch))
    return out


class _Stops(list):
    """Training pairs that stop the run (Ctrl-C) at the ``after``-th crop drawn after it."""

    def __init__(self, items, after):
        super().__init__(items)
        self.left = after

    def __getitem__(self, i):
        if self.left <= 0:
            raise KeyboardInterrupt
        self.left -= 1
        return super().__getitem__(i)


@pytest.fixture
def start(tmp_path):
    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4)
    net.add_tone_head(4)
    net.add_line_head(4)
    with torch.no_grad():  # a line map with ridges for the drawing to find
        net.line_head.out.bias.fill_(0.3)
    return save_edges(tmp_path / "start.pt", net)


def _cfg(start, out, **kw):
    base = dict(edges=str(start), out=str(out), steps=2, batch=2, crop=48, lr=5e-3, warmup=0,
                face_min=30.0, face_max=45.0, e2e_images=2, refine_steps=3, min_length=4.0, save_every=1)
    base.update(kw)
    return E2ETrainConfig(**base)


def _state(path):
    net, _ = load_edges(path, fold=False)
    return {k: v.clone() for k, v in net.state_dict().items()}


def test_e2e_run_moves_only_the_line_head_and_resumes(tmp_path, start):
    # a 3-step run stopped (Ctrl-C) after 2 steps, then resumed, equals 3 steps straight
    with pytest.raises(KeyboardInterrupt):
        train_lines_e2e(_cfg(start, tmp_path / "cut", steps=3), progress=False, faces=_Stops(_faces(), after=4))
    blob = torch.load(tmp_path / "cut" / "last.pt", weights_only=False)
    assert blob["step"] == 2 and blob["config"]["e2e_weight"] == 1.0
    assert json.loads((tmp_path / "cut" / "config.json").read_text())["refine_steps"] == 3
    ship = tmp_path / "ship.pt"
    rec = train_lines_e2e(_cfg(start, tmp_path / "cut", steps=3, ship=str(ship)), progress=False, faces=_faces())
    straight = train_lines_e2e(_cfg(start, tmp_path / "straight", steps=3), progress=False, faces=_faces())
    assert rec["step"] == straight["step"] == 3
    assert rec["strokes"] > 0 and rec["e2e"] > 0  # the rasterizer was in the loop
    h1 = torch.load(tmp_path / "cut" / "last.pt", weights_only=False)["head"]
    h2 = torch.load(tmp_path / "straight" / "last.pt", weights_only=False)["head"]
    assert all(torch.allclose(h1[k], h2[k], atol=1e-6) for k in h1)
    a, b = _state(start), _state(ship)
    assert a.keys() == b.keys()
    moved = [k for k in a if not torch.equal(a[k], b[k])]
    assert moved and all(k.startswith("line_head.") for k in moved)  # encoder, boundary and tone heads frozen
    assert any(k.startswith("line_head.d1") for k in moved)
    # the head of a training checkpoint ships onto the start network
    c = _state(export_lines_e2e(tmp_path / "cut" / "last.pt", tmp_path / "exp.pt"))
    assert all(torch.equal(c[k], h1[k[len("line_head."):]]) for k in c if k.startswith("line_head."))
    assert all(torch.equal(c[k], b[k]) for k in c)


def test_control_and_direct_route(tmp_path, start):
    ctl = train_lines_e2e(_cfg(start, tmp_path / "ctl", steps=1, e2e_weight=0.0), progress=False, faces=_faces())
    assert "e2e" not in ctl and "strokes" not in ctl  # the matched control: no rasterizer
    d = train_lines_e2e(_cfg(start, tmp_path / "dir", steps=1, e2e_weight=0.0, direct_weight=1.0,
                             ship=str(tmp_path / "d.pt")), progress=False, faces=_faces())
    assert d["direct"] > 0 and d["strokes"] > 0
    a, b = _state(start), _state(tmp_path / "d.pt")
    assert any(not torch.equal(a[k], b[k]) for k in a if k.startswith("line_head."))


def test_direct_route_gradient_reaches_the_map():
    from gan.edges.e2e_trainer import e2e_terms

    cfg = E2ETrainConfig(e2e_weight=0.0, direct_weight=1.0, e2e_images=1, min_length=4.0)
    logit = torch.full((1, 1, 40, 40), -4.0)
    logit[0, 0, 20, 5:35] = 4.0  # one horizontal line, drawn
    logit.requires_grad_(True)
    target = torch.zeros(1, 1, 40, 40)  # the artist drew nothing: the line should fade
    terms = e2e_terms(logit, target, torch.ones_like(target), cfg)
    terms["direct"].backward()
    g = logit.grad[0, 0]
    assert terms["strokes"] >= 1 and float(g[20].sum()) > 0  # descent lowers the map on the line
    assert float(g[5].abs().sum()) == 0


def test_bad_settings(tmp_path, start):
    for kw in (dict(e2e_images=3), dict(e2e_weight=-1.0), dict(direct_weight=float("nan")),
               dict(draw_low=0.5, draw_high=0.5), dict(crop=16), dict(steps=0), dict(radius=0.0),
               dict(refine_steps=-1), dict(face_min=50.0, face_max=40.0), dict(holdout_frac=1.0)):
        with pytest.raises(ValueError):
            _cfg(start, tmp_path / "x", **kw)
    no_head = save_edges(tmp_path / "plain.pt", PiDiNet(width=4, dil=4))
    with pytest.raises(CheckpointError, match="no line head"):
        train_lines_e2e(_cfg(no_head, tmp_path / "y"), progress=False, faces=_faces())
    with pytest.raises(ValueError, match="no training face"):
        train_lines_e2e(_cfg(start, tmp_path / "z"), progress=False, faces=[])
    cfg = _cfg(start, tmp_path / "w")
    assert dataclasses.asdict(cfg)["e2e_images"] == 2 and cfg.uses_rasterizer
