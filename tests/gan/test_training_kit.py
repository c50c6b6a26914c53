"""The training toolkit the trainers share (gan._training): config dataclass -> command line,
field checks, atomic checkpoints, JSON-lines logs and the learning-rate schedule; and the
``python -m gan.*`` entry points wired through it."""

from __future__ import annotations

import dataclasses
import doctest
import json
import math
import subprocess
import sys
import typing
from dataclasses import dataclass
from pathlib import Path

import pytest

from gan import _training
from gan._training import (JsonlLog, StepMeter, add_dataclass_flags, dataclass_from_args, load_config, lr_at,
                           parse_bool, read_jsonl, require_at_least, require_choice, require_in_range,
                           require_positive, warmup_cosine, write_config)

ROOT = Path(__file__).resolve().parents[2]


@dataclass
class _Cfg:
    """Every kind of field the trainers' configs have."""

    FIELD_HELP = {"steps": "optimiser steps (100% of them)"}

    name: str = "run"
    steps: int = 10
    lr: float = 0.5
    resume: bool = True
    limit: int | None = None
    extra: str | None = None
    out: str = ""

    def __post_init__(self):
        require_at_least(self, ("steps",))
        require_positive(self, ("lr",))


def _parse(argv, **kw):
    return dataclass_from_args(_Cfg, argv, prog="demo", description="a demo", **kw)


# --- config dataclass -> command line ----------------------------------------------------------

def test_flags_of_every_field_type_and_defaults_left_alone():
    assert _parse([]) == _Cfg()
    cfg = _parse(["--name", "x", "--steps", "3", "--lr", "1e-3", "--resume", "no", "--limit", "7",
                  "--extra", "e", "--out", "o"])
    assert cfg == _Cfg(name="x", steps=3, lr=1e-3, resume=False, limit=7, extra="e", out="o")
    assert isinstance(cfg.steps, int) and isinstance(cfg.lr, float) and cfg.resume is False
    assert _parse(["--limit", "none"]).limit is None and _parse(["--extra", "None"]).extra is None
    assert _parse(["--steps", "4"]).name == "run"  # a flag not given keeps the field's default


@pytest.mark.parametrize("text,want", [("1", True), ("true", True), ("Yes", True), ("ON", True),
                                       ("0", False), ("false", False), ("no", False), (" off ", False)])
def test_bool_words(text, want):
    assert parse_bool(text) is want
    assert _parse(["--resume", text]).resume is want


@pytest.mark.parametrize("argv,words", [
    (["--steps", "x"], "--steps"),              # not an int
    (["--steps", "1.5"], "--steps"),            # not an int either
    (["--lr", "fast"], "--lr"),                 # not a float
    (["--resume", "maybe"], "true or false"),   # not a yes/no word (used to mean False)
    (["--limit", "lots"], "--limit"),
    (["--steps", "0"], "steps must be >= 1"),   # the dataclass's own check, as a usage error
    (["--lr", "nan"], "lr must be a finite number > 0"),
    (["--lr", "-1"], "lr must be"),
    (["--no-such-flag", "1"], "unrecognized arguments"),
])
def test_bad_values_are_usage_errors_that_name_the_flag(argv, words, capsys):
    with pytest.raises(SystemExit) as e:
        _parse(argv)
    assert e.value.code == 2
    assert words in capsys.readouterr().err


def test_required_flags_help_and_a_config_file(tmp_path, capsys):
    with pytest.raises(SystemExit):
        _parse([], required=("out",))
    assert "--out" in capsys.readouterr().err
    assert _parse(["--out", "o"], required=("out",)).out == "o"
    with pytest.raises(SystemExit) as e:
        _parse(["--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert "optimiser steps (100% of them) (default: 10)" in text and "--resume BOOL" in text
    assert "--steps N" in text and "--lr X" in text and "--name TEXT" in text
    # --config: a saved config.json to start from; the flags override it; unknown keys ignored
    write_config(tmp_path / "config.json", _Cfg(name="saved", steps=5))
    data = json.loads((tmp_path / "config.json").read_text())
    data["gone"] = 1
    (tmp_path / "config.json").write_text(json.dumps(data))
    cfg = _parse(["--config", str(tmp_path / "config.json"), "--steps", "6"], config_flag=True)
    assert cfg == _Cfg(name="saved", steps=6)
    assert load_config(_Cfg, tmp_path / "config.json") == dataclasses.asdict(_Cfg(name="saved", steps=5))


def test_real_annotations_too_and_flags_added_to_a_parser():
    """A dataclass whose annotations are types (no ``from __future__ import annotations``)."""
    import argparse

    Real = dataclasses.make_dataclass("Real", [("n", int, 1), ("x", float, 0.5), ("flag", bool, False),
                                               ("lim", typing.Optional[int], None), ("s", str, "a")])
    assert dataclass_from_args(Real, ["--n", "2", "--x", "3", "--flag", "yes", "--lim", "4"], prog="r") == \
        Real(n=2, x=3.0, flag=True, lim=4)
    ap = argparse.ArgumentParser()
    add_dataclass_flags(ap, Real, helps={"n": "how many"})
    assert vars(ap.parse_args(["--s", "b"])) == {"s": "b"}  # only what was given: the defaults stay the class's
    assert "how many (default: 1)" in ap.format_help()


def test_each_trainer_entry_point_builds_its_config(monkeypatch):
    """The ``main`` of every trainer parses its flags into its config and hands it on."""
    from gan.edges import e2e_trainer, edge_trainer, line_trainer, tone_trainer
    from gan.translator import trainer

    seen = []
    for mod, fn in ((edge_trainer, "train_edges"), (line_trainer, "train_lines"), (tone_trainer, "train_tone"),
                    (e2e_trainer, "train_lines_e2e"), (trainer, "train")):
        monkeypatch.setattr(mod, fn, lambda cfg, **kw: seen.append(cfg) or {})
    import gan.train

    assert edge_trainer.main(["--bsds", "b", "--steps", "5", "--limit", "3", "--conv", "dense"]) == 0
    assert line_trainer.main(["--cufs", "a,b", "--bsds", "b", "--edges", "e.pt", "--out", "o",
                              "--line-stages", "2", "--stage-lr", "0.5"]) == 0
    assert tone_trainer.main(["--cufs", "c", "--edges", "e.pt", "--out", "o.pt", "--steps", "7"]) == 0
    assert e2e_trainer.main(["--cufs", "c", "--edges", "e.pt", "--out", "o", "--e2e-weight", "0"]) == 0
    assert gan.train.main(["--pairs", "p", "--base", "4", "--depth", "2", "--crop", "32", "--resume", "false"]) == 0
    edges, lines, tone, e2e, tr = seen
    assert (edges.bsds, edges.steps, edges.limit, edges.conv) == ("b", 5, 3, "dense")
    assert lines.roots() == ["a", "b"] and lines.line_stages == 2 and lines.stage_lr == 0.5
    assert (tone.steps, tone.out) == (7, "o.pt")
    assert e2e.e2e_weight == 0.0 and not e2e.uses_rasterizer
    assert (tr.pairs, tr.base, tr.crop, tr.resume) == ("p", 4, 32, False)
    with pytest.raises(SystemExit):  # a required flag missing
        line_trainer.main(["--cufs", "a"])
    with pytest.raises(SystemExit):  # a value the config refuses: a usage error, not a traceback
        edge_trainer.main(["--bsds", "b", "--stages", "3"])


def test_python_m_entry_points_answer_help():
    """Every ``python -m gan.X`` command of the docs runs its module's main (one interpreter)."""
    mods = ["gan.train_edges", "gan.train_tone", "gan.train_lines", "gan.train_lines_e2e", "gan.train",
            "gan.eval_edges"]
    code = ("import runpy, sys\n"
            f"for m in {mods!r}:\n"
            "    sys.argv = [m, '--help']\n"
            "    try:\n"
            "        runpy.run_module(m, run_name='__main__', alter_sys=True)\n"
            "        print(m, 'returned')\n"
            "    except SystemExit as e:\n"
            "        print(m, 'exit', e.code)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300,
                       env={**__import__("os").environ, "OMP_NUM_THREADS": "1"})
    assert r.returncode == 0, r.stderr[-2000:]
    for m in mods:
        assert f"{m} exit 0" in r.stdout, r.stdout + r.stderr[-2000:]
    assert "usage: python -m gan.train_lines" in r.stdout and "--line-stages N" in r.stdout


# --- field checks -------------------------------------------------------------------------------

def test_field_checks_name_the_field_and_the_rule():
    @dataclass
    class C:
        a: int = 1
        b: float = 0.5
        c: str = "x"

    require_at_least(C(), ("a",))
    require_at_least(C(a=0), ("a",), 0)
    with pytest.raises(ValueError, match=r"^a must be >= 1, got 0$"):
        require_at_least(C(a=0), ("a",))
    require_positive(C(), ("b",))
    require_positive(C(b=0.0), ("b",), allow_zero=True)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="b must be a finite number > 0"):
            require_positive(C(b=bad), ("b",))
    with pytest.raises(ValueError, match="b must be a finite number >= 0"):
        require_positive(C(b=-0.1), ("b",), allow_zero=True)
    require_in_range(C(b=1.0), ("b",))
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ValueError, match=r"b must be in \[0, 1\]"):
            require_in_range(C(b=bad), ("b",))
    with pytest.raises(ValueError, match=r"b must be in \[0, 1\)"):
        require_in_range(C(b=1.0), ("b",), hi_open=True)
    require_choice(C(), "c", ("x", "y"))
    with pytest.raises(ValueError, match=r"c must be one of 'x', 'y'; got 'z'"):
        require_choice(C(c="z"), "c", ("x", "y"))


def test_the_configs_refuse_what_would_crash_later():
    torch = pytest.importorskip("torch")  # noqa: F841
    from gan import E2ETrainConfig, EdgeTrainConfig, LineTrainConfig, PainterConfig, ToneTrainConfig, TrainConfig

    for cls, kw, words in ((EdgeTrainConfig, {"save_every": 0}, "save_every"), (EdgeTrainConfig, {"lr": 0}, "lr"),
                           (EdgeTrainConfig, {"conv": "sparse"}, "conv"), (EdgeTrainConfig, {"eta": 2}, "eta"),
                           (LineTrainConfig, {"crop": 16}, "crop must be >= 32"),
                           (LineTrainConfig, {"init": "old"}, "init"),
                           (E2ETrainConfig, {"holdout_frac": 1.0}, "holdout_frac"),
                           (E2ETrainConfig, {"band": -1}, "band"),
                           (ToneTrainConfig, {"lr": float("nan")}, "lr"),
                           (TrainConfig, {"pairs": "x", "gan_mode": "wgan"}, "gan_mode"),
                           (TrainConfig, {"pairs": "x", "w_tv": -1}, "w_tv"),
                           (PainterConfig, {"photos": "x", "decoder": "cnn"}, "decoder")):
        with pytest.raises(ValueError, match=words):
            cls(**kw)


# --- checkpoints ---------------------------------------------------------------------------------

def test_checkpoint_round_trip_and_clear_errors(tmp_path):
    torch = pytest.importorskip("torch")
    from gan import CheckpointError, read_checkpoint
    from gan._training import jsonable, load_training_state, save_checkpoint

    blob = {"format": "sketchify-test", "model": {"w": torch.arange(6.0).view(2, 3)}, "step": 3,
            "extra": jsonable({"path": Path("a/b"), "n": 1})}
    p = save_checkpoint(tmp_path / "sub" / "ck.pt", blob)
    assert p == tmp_path / "sub" / "ck.pt"
    back = read_checkpoint(p, ("sketchify-test",), "test")
    assert torch.equal(back["model"]["w"], blob["model"]["w"]) and back["extra"] == {"path": "a/b", "n": 1}
    assert load_training_state(p, formats=("sketchify-test",))["step"] == 3
    with pytest.raises(CheckpointError, match="test model file not found"):
        read_checkpoint(tmp_path / "none.pt", ("sketchify-test",), "test")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="junk.pt: not a readable checkpoint"):
        read_checkpoint(tmp_path / "junk.pt", ("sketchify-test",), "test")
    with pytest.raises(CheckpointError, match="not a sketchify painter checkpoint"):
        read_checkpoint(p, ("sketchify-painter",), "painter")
    with pytest.raises(CheckpointError, match="not a sketchify e2e checkpoint"):
        load_training_state(p, formats=("sketchify-e2e",), what="e2e")
    assert isinstance(CheckpointError("x"), ValueError)


def test_checkpoint_write_is_atomic(tmp_path, monkeypatch):
    """A write that fails half way leaves the old file whole and no temporary file behind."""
    torch = pytest.importorskip("torch")
    from gan._training import load_training_state, save_checkpoint

    p = save_checkpoint(tmp_path / "last.pt", {"step": 1})
    before = p.read_bytes()

    def half_then_fail(obj, f):
        f.write(b"half a checkpoint")
        raise KeyboardInterrupt  # even Ctrl-C in the middle

    monkeypatch.setattr(torch, "save", half_then_fail)
    with pytest.raises(KeyboardInterrupt):
        save_checkpoint(p, {"step": 2})
    monkeypatch.undo()
    assert p.read_bytes() == before and load_training_state(p)["step"] == 1
    assert sorted(x.name for x in tmp_path.iterdir()) == ["last.pt"]


# --- logs ----------------------------------------------------------------------------------------

def test_jsonl_log_appends_flushes_and_echoes(tmp_path, capsys):
    p = tmp_path / "log.jsonl"
    with JsonlLog(p) as log:
        log.write({"step": 1, "loss": 0.5})
        assert read_jsonl(p) == [{"step": 1, "loss": 0.5}]  # on disk before the log is closed
    with JsonlLog(p, echo=True) as log:  # a resumed run goes on in the same file
        log.write({"step": 2, "loss": 0.25})
    assert read_jsonl(p) == [{"step": 1, "loss": 0.5}, {"step": 2, "loss": 0.25}]
    assert capsys.readouterr().out == '{"step": 2, "loss": 0.25}\n'
    assert p.read_text().count("\n") == 2


def test_step_meter_means_since_the_last_record():
    torch = pytest.importorskip("torch")
    m = StepMeter()
    m.add({"loss": torch.tensor(1.0, requires_grad=True) * 1, "n": 2})
    m.add({"loss": torch.tensor(2.0), "n": 4.0})
    rec = m.record(7, 0.125)
    assert list(rec) == ["step", "lr", "s_per_step", "loss", "n", "time"]
    assert (rec["step"], rec["lr"], rec["loss"], rec["n"]) == (7, 0.125, 1.5, 3.0)
    assert rec["s_per_step"] >= 0 and len(rec["time"]) == 19
    m.reset()
    m.add({"loss": 1 / 3})
    assert m.record(8, 0.1)["loss"] == 0.33333


# --- learning rate -------------------------------------------------------------------------------

def _old_edges_lr(lr, lr_min, warmup, steps, cycle_start, step):
    """The outline trainer's schedule before the toolkit (gan/_edgetrain.py ``_lr_at``)."""
    s = step - cycle_start
    if s < warmup:
        return lr * (max(s, 0) + 1) / warmup
    t = min(1.0, (s - warmup) / max(1, steps - cycle_start - warmup))
    return lr_min + 0.5 * (lr - lr_min) * (1 + math.cos(math.pi * t))


def _old_lines_lr(lr, lr_min, warmup, steps, step):
    """The line (and end-to-end) trainers' schedule before the toolkit (gan/_linetrain.py)."""
    if step < warmup:
        return lr * (step + 1) / warmup
    t = min(1.0, (step - warmup) / max(1, steps - warmup))
    return lr_min + 0.5 * (lr - lr_min) * (1 + math.cos(math.pi * t))


@pytest.mark.parametrize("lr,lr_min,warmup,steps,start", [(2e-3, 1e-5, 300, 3000, 0), (2e-3, 2e-5, 100, 700, 0),
                                                          (5e-4, 1e-5, 10, 150, 0), (1e-3, 1e-5, 200, 2100, 1600),
                                                          (1e-3, 0.0, 0, 50, 0)])
def test_schedule_is_the_old_one_bit_for_bit(lr, lr_min, warmup, steps, start):
    for step in range(0, steps + 2):
        got = warmup_cosine(step, lr=lr, lr_min=lr_min, warmup=warmup, steps=steps, start=start)
        assert got == _old_edges_lr(lr, lr_min, warmup, steps, start, step)
        if start == 0:
            assert got == _old_lines_lr(lr, lr_min, warmup, steps, step)


def test_schedule_shape_and_lr_at_a_config():
    kw = dict(lr=1e-3, lr_min=1e-5, warmup=100, steps=1000)
    assert warmup_cosine(0, **kw) == pytest.approx(1e-5) and warmup_cosine(99, **kw) == pytest.approx(1e-3)
    assert warmup_cosine(550, **kw) == pytest.approx(0.5 * (1e-3 + 1e-5))
    assert warmup_cosine(1000, **kw) == pytest.approx(1e-5) and warmup_cosine(5000, **kw) == pytest.approx(1e-5)
    assert all(warmup_cosine(s, **kw) > warmup_cosine(s + 1, **kw) for s in range(100, 999))
    # a warm restart at 1000: the steps before it untouched by the new cycle's cosine
    assert warmup_cosine(1000, **kw, start=1000) == pytest.approx(1e-5)
    assert warmup_cosine(1099, **{**kw, "steps": 2000}, start=1000) == pytest.approx(1e-3)

    @dataclass
    class NoRestart:
        lr: float = 1e-3
        lr_min: float = 1e-5
        warmup: int = 100
        steps: int = 1000

    @dataclass
    class Restart(NoRestart):
        cycle_start: int = 500

    assert lr_at(NoRestart(), 550) == warmup_cosine(550, **kw)
    assert lr_at(Restart(), 550) == warmup_cosine(550, **kw, start=500)


def test_the_toolkits_examples_run():
    for mod in (_training.args, _training.logs, _training.schedule):
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert res.attempted > 0 and res.failed == 0, mod.__name__
