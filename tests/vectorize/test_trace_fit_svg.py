import numpy as np
import pytest
from scipy import ndimage as ndi

import vectorize
from vectorize import FitParams, StrokeSet, fit_paths, read_svg, to_svg, trace_paths


def _iou_chamfer(a, b):
    inter = (a & b).sum()
    union = (a | b).sum()
    da = ndi.distance_transform_edt(~a)
    db = ndi.distance_transform_edt(~b)
    return inter / max(union, 1), (da[b].mean() + db[a].mean()) / 2


def test_crossing_lines_stay_whole(line_art):
    paths = trace_paths(line_art)
    lengths = sorted((p.length for p in paths), reverse=True)
    # horizontal 140 px and vertical 100 px lines each come out as one path through the crossing
    assert lengths[0] > 125 and any(90 < L < 110 for L in lengths[:4])
    assert any(p.closed for p in paths)  # the circle
    widths = np.concatenate([p.widths for p in paths])
    assert 4.0 <= np.median(widths) <= 6.0  # cv2 thickness 3 draws 5 px wide lines


def test_spurs_pruned_and_gaps_bridged():
    img = np.zeros((60, 100), np.float32)
    img[29:32, 5:45] = 1
    img[29:32, 47:95] = 1  # a 2 px gap
    img[26:29, 60] = 1  # a 3 px spur
    paths = trace_paths(img, gap=5, spur_length=6)  # skeleton ends retreat ~1 px each
    assert len(paths) == 1 and paths[0].length > 80


def test_fit_economy_and_fidelity(line_art, render):
    strokes = vectorize.vectorize_ink(line_art)
    assert 4 <= len(strokes) <= 30  # lines are 1 segment each, circle and S a few
    svg, rep = to_svg(strokes, 160, 120)
    ink = render(svg, 160, 120) > 0.5
    iou, ch = _iou_chamfer(line_art > 0.5, ink)
    assert iou > 0.6 and ch < 1.0, (iou, ch)
    assert rep["segments"] == len(strokes) and rep["paths"] == strokes.n_chains


def test_regularizer_weights_change_the_fit(line_art):
    few = fit_paths(trace_paths(line_art), FitParams(lam_count=200, tolerance=3))
    many = fit_paths(trace_paths(line_art), FitParams(lam_count=0, tolerance=0.4))
    assert len(few) < len(many)
    with pytest.raises(ValueError):
        FitParams(tolerance=0)
    with pytest.raises(ValueError):
        FitParams(lam_len=-1)


def test_svg_roundtrip_and_byte_stable(line_art, render):
    s = vectorize.vectorize_ink(line_art)
    a, _ = to_svg(s, 160, 120)
    b, _ = to_svg(s, 160, 120)
    assert a == b and "M" in a and "Q" in a and "stroke-linecap=\"round\"" in a
    back, size = read_svg(a)
    assert size == {"width": 160, "height": 120}
    assert len(back) == len(s)
    # the same curves (order may differ after pen ordering): compare re-renders
    a2, _ = to_svg(back, 160, 120, order=False)
    assert np.abs(render(a, 160, 120) - render(a2, 160, 120)).mean() < 0.01


def test_paper_size_and_roundtrip(line_art, render):
    s = vectorize.vectorize_ink(line_art)
    svg, _ = to_svg(s, 160, 120, paper="a4", margin_mm=15, width_mode="variable")
    assert 'width="297mm" height="210mm"' in svg  # landscape drawing on landscape A4
    page = render(svg, 297, 210)  # 1 px per mm
    assert page[:14].max() < 0.3 and page[:, :14].max() < 0.3  # the margins stay blank
    assert page.max() > 0.5
    back, _ = read_svg(svg)
    ref, _ = to_svg(s, 160, 120)
    ref_back, _ = read_svg(ref)
    np.testing.assert_allclose(np.sort(back.control.ravel()), np.sort(ref_back.control.ravel()), atol=0.05)
    with pytest.raises(ValueError, match="paper"):
        to_svg(s, 160, 120, paper="b7")


def test_pen_travel_is_reduced(line_art):
    rng = np.random.default_rng(0)
    s = vectorize.vectorize_ink(line_art)
    perm = rng.permutation(s.n_chains)
    chains = s.chains()
    shuffled = StrokeSet.concat([s.subset(chains[i]) for i in perm])
    ordered, rep = vectorize.order_chains(shuffled)
    assert rep["travel_after"] <= rep["travel_before"]
    assert len(ordered) == len(shuffled)


def test_layers(line_art):
    s = vectorize.vectorize_ink(line_art)
    svg, _ = to_svg(s, 160, 120, layers=np.arange(len(s)) % 2, order=False)
    assert svg.count('inkscape:groupmode="layer"') == 2


def test_blank_all_ink_and_tiny(render):
    blank = vectorize.vectorize_ink(np.zeros((50, 50), np.float32))
    assert len(blank) == 0
    svg, rep = to_svg(blank, 50, 50)
    assert "<svg" in svg and rep["segments"] == 0
    assert render(svg, 50, 50).max() == 0
    full = vectorize.vectorize_ink(np.ones((40, 40), np.float32))
    assert len(full) < 20  # a solid blob: its skeleton, not a hang
    assert len(vectorize.vectorize_ink(np.ones((1, 1), np.float32))) == 0
    with pytest.raises(ValueError):
        vectorize.vectorize_ink(np.zeros((4, 4, 3), np.float32))
    with pytest.raises(ValueError):
        vectorize.vectorize_ink(np.zeros((4, 4), np.float32), detail="extreme")


def test_strokeset_contract(tmp_path):
    s = StrokeSet(np.zeros((2, 3, 2)), group=[0, 0])
    assert s.radius.shape == (2, 2) and s.n_chains == 1
    p = s.save_npz(tmp_path / "s.npz")
    t = StrokeSet.load_npz(p)
    np.testing.assert_array_equal(t.control, s.control)
    with pytest.raises(ValueError):
        StrokeSet(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError):
        StrokeSet(np.zeros((1, 3, 2)), radius=[[-1, 1]])
    torch = pytest.importorskip("torch")
    tt = s.to_torch(requires_grad=True)
    assert tt["control"].requires_grad and tt["control"].dtype == torch.float32
    u = StrokeSet.from_torch(tt["control"], tt["radius"])
    np.testing.assert_array_equal(u.control, s.control)


def test_polish_gradient_matches_finite_differences():
    from vectorize._fit import _polish_energy

    rng = np.random.default_rng(0)
    S = 4
    P0, P1, P2 = (rng.normal(size=(S, 2)) * 5 for _ in range(3))
    seg = np.repeat(np.arange(S), 6)
    pts = rng.normal(size=(len(seg), 2)) * 5
    t = rng.uniform(size=len(seg))
    prm = FitParams(lam_len=0.3, lam_curv=2.0)
    _, g = _polish_energy(P0, P1, P2, pts, seg, t, prm)
    num = np.zeros_like(P1)
    h = 1e-6
    for s in range(S):
        for i in range(2):
            d = np.zeros_like(P1)
            d[s, i] = h
            num[s, i] = (_polish_energy(P0, P1 + d, P2, pts, seg, t, prm)[0]
                         - _polish_energy(P0, P1 - d, P2, pts, seg, t, prm)[0]) / (2 * h)
    np.testing.assert_allclose(g, num, rtol=1e-5, atol=1e-5)


def test_detail_levels_are_named_records():
    import dataclasses

    from vectorize import DETAIL_LEVELS, DetailLevel, detail_params

    assert list(DETAIL_LEVELS) == ["low", "medium", "high"]
    assert DETAIL_LEVELS["low"] == DetailLevel(tolerance=2.0, lam_count=20.0, min_length=16.0)
    assert detail_params("high").tolerance == DETAIL_LEVELS["high"].tolerance
    with pytest.raises(dataclasses.FrozenInstanceError):
        DETAIL_LEVELS["low"].tolerance = 1.0
