"""The BSDS500 runner on a tiny synthetic data set in the standard layout."""

import numpy as np
import pytest

pytest.importorskip("pyEdgeEval")

from evaluation import EDGE_METHODS, edge_method, format_ratios, time_methods  # noqa: E402
from evaluation.bsds import list_bsds_images, run_bsds, score_bsds  # noqa: E402
from filters import dog_line_offset  # noqa: E402
from sketchify import save_image  # noqa: E402




def test_list_images(tiny_bsds, tmp_path):
    assert [p.stem for p in list_bsds_images(tiny_bsds, "val")] == ["000", "001"]
    with pytest.raises(FileNotFoundError, match="not a BSDS500 root"):
        list_bsds_images(tmp_path, "val")


def test_perfect_and_wrong_predictions(tiny_bsds, tmp_path):
    good, bad = tmp_path / "good", tmp_path / "bad"
    for i in range(2):
        b = np.zeros((150, 200), np.float32)
        b[60 + 5 * i, :] = 1.0
        save_image(good / f"{i:03d}.png", b)
        w = np.zeros((150, 200), np.float32)
        w[:, 100] = 1.0  # a vertical line where there is no boundary
        save_image(bad / f"{i:03d}.png", w)
    r = score_bsds(good, tiny_bsds, "val", thresholds=5, nproc=1, nms=False)
    assert r["ODS_f1"] > 0.95 and r["OIS_f1"] > 0.95
    r = score_bsds(bad, tiny_bsds, "val", thresholds=5, nproc=1, nms=False)
    assert r["ODS_f1"] < 0.2


@pytest.mark.parametrize("method", list(EDGE_METHODS))
def test_run_every_method(method, tiny_bsds, tmp_path):
    r = run_bsds(method, tiny_bsds, split="val", out_dir=tmp_path / "res", thresholds=5, nproc=1,
                 progress=False)
    assert r["n_images"] == 2 and 0 <= r["AP"] <= 1
    assert r["ODS_f1"] > 0.8, r  # a clean step edge is found by every method
    assert (tmp_path / "res" / f"{method}_val" / "summary.json").exists()


def test_subset_and_unknown_method(tiny_bsds, tmp_path):
    r = run_bsds("canny", tiny_bsds, out_dir=tmp_path, subset=1, thresholds=3, nproc=1, progress=False)
    assert r["n_images"] == 1
    with pytest.raises(ValueError, match="method must be one of"):
        edge_method("hed")


def test_dog_line_offset_grows_with_scale():
    assert 0.5 < dog_line_offset(0, 1.0, 0.99) < dog_line_offset(2.0, 1.0, 0.99) < 5


def test_timing_harness():
    calls = []
    res = time_methods({"a": lambda im: calls.append("a"), "b": lambda im: calls.append("b")},
                       {"img": np.zeros((2, 2))}, repeats=2, warmup=0)
    assert calls == ["a", "b", "a", "b"]  # interleaved
    assert set(res["img"]) == {"a", "b"}
    table = format_ratios({"x": {"a": 1.0, "b": 2.0}}, baseline="a")
    assert "| b | 2000.0 | 2.00 |" in table
    with pytest.raises(ValueError):
        format_ratios({"x": {"a": 1.0}}, baseline="zzz")
    with pytest.raises(ValueError):
        time_methods({}, {}, repeats=0)
