"""sketchify compare: the registry, the report builder and the CLI, on tiny inputs."""

import json

import numpy as np
import pytest
from PIL import Image

from evaluation.compare import METHODS, Output, compare, method_status
from sketchify import save_image


def _photos(d, n=2):
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for i in range(n):
        img = np.full((60, 80, 3), 0.85, np.float32)
        img[15 + 5 * i : 45, 20:55] = 0.15
        out.append(save_image(d / f"p{i}.png", img))
    return out


def test_registry_calling_convention():
    img = np.full((40, 50, 3), 0.8, np.float32)
    img[10:30, 10:30] = 0.1
    status = method_status(list(METHODS))
    assert {"xdog", "canny", "pencil", "cv2.pencilSketch", "cv2.stylization", "potrace",
            "autotrace-centerline", "vtracer", "learned", "ink (vector)"} <= set(METHODS)
    for name, m in METHODS.items():
        if status[name] is not None:
            assert isinstance(status[name], str) and status[name]
            continue
        o = m.run(img)
        assert isinstance(o, Output)
        assert o.rendered.shape == (40, 50) and 0 <= o.rendered.min() and o.rendered.max() <= 1, name
        if o.edges is not None:
            assert o.edges.shape == (40, 50)
        if m.kind == "vector" or name in ("potrace", "vtracer", "autotrace-centerline"):
            assert o.svg.startswith("<") and o.segments >= 0
    with pytest.raises(ValueError, match="unknown method"):
        method_status(["hed"])


def test_report_on_two_photos_schema_and_a_corrupt_one(tmp_path):
    photos = _photos(tmp_path / "in")
    bad = tmp_path / "in" / "broken.jpg"
    bad.write_bytes(b"\xff\xd8\xffnot really")
    res = compare(photos + [bad], ["photo (gray)", "xdog", "ink (vector)"], tmp_path / "rep", progress=False)
    for f in ("report.md", "report.html", "results.json", "sheets/p0.jpg", "sheets/p1.jpg"):
        assert (tmp_path / "rep" / f).exists(), f
    data = json.loads((tmp_path / "rep" / "results.json").read_text())
    assert set(data) >= {"methods", "skipped", "failures", "photos", "table", "protocol"}
    assert set(data["photos"]) == {"p0", "p1"}
    assert len(data["failures"]) == 1 and "broken.jpg" in data["failures"][0]["photo"]
    row = data["table"]["ink (vector)"]
    assert row["n"] == 2 and row["segments"] > 0 and row["svg_bytes"] > 0 and row["seconds_per_photo"] > 0
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "| xdog |" in md and "broken.jpg" in md
    sheet = np.asarray(Image.open(tmp_path / "rep" / "sheets" / "p0.jpg"))
    assert sheet.shape[1] > 3 * 80  # photo + three methods side by side
    assert res["table"]["xdog"]["n"] == 2


def test_missing_outside_tool_is_skipped_with_a_line(tmp_path, monkeypatch):
    import evaluation._tracers as tr

    monkeypatch.setattr(tr.shutil, "which", lambda name: None)
    res = compare(_photos(tmp_path / "in", 1), ["xdog", "potrace"], tmp_path / "rep", progress=False)
    assert "potrace" in res["skipped"] and "not installed" in res["skipped"]["potrace"]
    assert "potrace" not in res["table"]
    assert "potrace" in (tmp_path / "rep" / "report.md").read_text()


def test_boundary_scores_with_bsds_ground_truth(tiny_bsds, tmp_path):
    pytest.importorskip("pyEdgeEval")
    res = compare([], ["canny", "photo (gray)"], tmp_path / "rep", bsds=tiny_bsds, split="val",
                  thresholds=5, progress=False)
    row = res["table"]["canny"]
    assert row["ODS"] > 0.8 and 0 <= row["AP"] <= 1 and row["n_gt"] == 2
    assert "ODS" not in res["table"]["photo (gray)"]  # no edge map: not scored
    assert (tmp_path / "rep" / "pr.png").exists()


def test_pair_scores(tmp_path):
    d = tmp_path / "pairs"
    photos = _photos(d / "photos")
    (d / "sketches").mkdir()
    for p in photos:
        g = np.asarray(Image.open(p).convert("L"))
        Image.fromarray(g).save(d / "sketches" / p.name)  # the "artist" drew the gray photo
    res = compare([], ["photo (gray)", "xdog"], tmp_path / "rep", pairs_dir=d, progress=False)
    assert res["table"]["photo (gray)"]["ssim"] == pytest.approx(1.0, abs=0.02)
    assert res["table"]["xdog"]["ssim"] < res["table"]["photo (gray)"]["ssim"]
    assert res["table"]["xdog"]["n_pairs"] == 2
