"""Stage B v2 outline network: PDC folding, shapes, the consensus loss, training, checkpoints."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gan import CheckpointError, PiDiNet, consensus_bce, dice_loss, load_edges, pdc_kernel, save_edges  # noqa: E402
from gan import EdgeTrainConfig  # noqa: E402
from gan.edges import PDC_TYPES, EdgeAugmenter, edge_loss, pdc_explicit  # noqa: E402


pytestmark = pytest.mark.usefixtures("one_torch_thread")  # tests/conftest.py


@pytest.mark.parametrize("kind", PDC_TYPES)
@pytest.mark.parametrize("groups", [1, 4])
def test_folded_kernel_equals_the_pixel_differences(kind, groups):
    g = torch.Generator().manual_seed(0)
    w = torch.randn(8, 8 // groups, 3, 3, generator=g, dtype=torch.float64)
    x = torch.randn(2, 8, 11, 13, generator=g, dtype=torch.float64)
    k, pad = pdc_kernel(w, kind)
    folded = torch.nn.functional.conv2d(x, k, padding=pad, groups=groups)
    assert torch.allclose(folded, pdc_explicit(x, w, kind, groups=groups), atol=1e-10)


def test_central_difference_ignores_flat_regions():
    w = torch.randn(3, 1, 3, 3, dtype=torch.float64)
    k, pad = pdc_kernel(w, "cd")
    flat = torch.full((1, 3, 9, 9), 0.7, dtype=torch.float64)
    y = torch.nn.functional.conv2d(flat, k, padding=pad, groups=3)
    assert y[..., 2:-2, 2:-2].abs().max() < 1e-12  # a difference operator: 0 on constant input


def test_folded_network_equals_unfolded():
    torch.manual_seed(0)
    net = PiDiNet(width=8, dil=4).eval()
    x = torch.rand(2, 3, 37, 45)
    with torch.no_grad():
        ref = net(x)
        folded = copy.deepcopy(net).fold()
        out = folded(x)
    assert not any(type(m).__name__ == "PDCConv" for m in folded.modules())
    for a, b in zip(ref, out):
        assert torch.allclose(a, b, atol=1e-5)


@pytest.mark.parametrize("shape", [(1, 3, 32, 32), (2, 3, 41, 57), (1, 3, 9, 15)])
def test_side_outputs_have_the_input_size(shape):
    outs = PiDiNet(width=4, dil=4)(torch.rand(*shape))
    assert len(outs) == 5 and all(tuple(o.shape) == (shape[0], 1, *shape[2:]) for o in outs)


@pytest.mark.parametrize("stages", [4, 5])
def test_side_outputs_stay_on_their_pixels_at_any_size(stages):
    # A side output's pixel k pools input pixels [k 2^i, (k+1) 2^i): cutting rows and columns off
    # the bottom-right must not move the maps anywhere else. Resizing each side straight to
    # (H, W) stretched it instead, by up to 2^i - 1 px across a photo whose size is not a
    # multiple of 2^i (481 x 321 BSDS photos: 7 px at the far edge at stride 8).
    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=0, stages=stages).eval()  # no context module: a short receptive field
    x = torch.rand(1, 3, 256, 256)
    with torch.no_grad():
        full, cut = net(x), net(x[:, :, :251, :243])
    assert all(tuple(o.shape[-2:]) == (251, 243) for o in cut)
    for a, b in zip(full, cut):
        assert torch.allclose(a[..., :32, :32], b[..., :32, :32], atol=1e-5)
    if stages == 4:  # the tone decoder's upsampling too
        net.add_tone_head(width=4).eval()
        with torch.no_grad():
            (_, t_full), (_, t_cut) = net.sketch(x), net.sketch(x[:, :, :251, :243])
        assert t_cut.shape[-2:] == (251, 243)
        assert torch.allclose(t_full[..., :32, :32], t_cut[..., :32, :32], atol=1e-5)


def test_bad_arguments():
    with pytest.raises(ValueError, match="width"):
        PiDiNet(width=0)
    with pytest.raises(ValueError, match="layout"):
        PiDiNet(layout=["cd"] * 3)
    with pytest.raises(ValueError, match="conv"):
        PiDiNet(conv="sparse")
    with pytest.raises(ValueError, match="expected input"):
        PiDiNet(width=4)(torch.rand(1, 1, 16, 16))


def test_consensus_loss_ignores_pixels_few_annotators_drew():
    t = torch.zeros(1, 1, 8, 8)
    t[0, 0, 2, :] = 1.0   # everybody drew this row: edge
    t[0, 0, 5, :] = 0.1   # one annotator in ten: ignored
    valid = torch.ones_like(t)
    base = torch.zeros_like(t)
    l0 = consensus_bce(base, t)
    changed = base.clone()
    changed[0, 0, 5, :] = 25.0  # any prediction on the ignored row leaves the loss unchanged
    assert torch.allclose(consensus_bce(changed, t), l0)
    assert torch.allclose(dice_loss(changed, t), dice_loss(base, t))
    valid[0, 0, :, 4:] = 0  # the area outside a rotated photo: ignored too
    outside = base.clone()
    outside[0, 0, 7, 6] = 25.0
    assert torch.allclose(consensus_bce(outside, t, valid=valid), consensus_bce(base, t, valid=valid))
    # and a perfect prediction beats an uninformed one by a wide margin
    perfect = torch.where(t >= 0.3, 20.0, -20.0)
    assert consensus_bce(perfect, t) < 0.01 * l0 and dice_loss(perfect, t) < 1e-3


def _toy_data(n=3, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        img = np.full((48, 56, 3), 200, np.uint8)
        y0, x0 = rng.integers(8, 20, 2)
        img[y0:y0 + 20, x0:x0 + 24] = 40
        b = np.zeros((48, 56), np.uint8)
        b[y0, x0:x0 + 24] = b[y0 + 19, x0:x0 + 24] = 1
        b[y0:y0 + 20, x0] = b[y0:y0 + 20, x0 + 23] = 1
        out.append((img, [b, b, b]))
    return out


def test_augmenter_crops_and_ignores_outside():
    aug = EdgeAugmenter(_toy_data(), crop=32, scale_min=0.5, scale_max=1.5, rotations=16)
    x, t, v = aug.batch(6, np.random.default_rng(1))
    assert x.shape == (6, 3, 32, 32) and t.shape == v.shape == (6, 1, 32, 32)
    assert float(x.min()) >= 0 and float(x.max()) <= 1 and float(t.max()) <= 1
    assert set(np.unique(v.numpy())) <= {0.0, 1.0}


def test_a_few_steps_lower_the_loss_by_a_wide_margin():
    """Overfit one fixed batch: the loss must fall to well under half (not a near thing)."""
    torch.manual_seed(0)
    net = PiDiNet(width=8, dil=4)
    aug = EdgeAugmenter(_toy_data(), crop=40, scale_min=1.0, scale_max=1.0, rotations=1, n_scales=1)
    x, t, v = aug.batch(4, np.random.default_rng(0))
    cfg = EdgeTrainConfig()
    opt = torch.optim.Adam(net.parameters(), lr=1e-2)
    losses = []
    for _ in range(60):
        loss = edge_loss(net(x), t, v, cfg)["loss"]
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    assert losses[-1] < 0.5 * losses[0], losses[::10]


def test_lr_schedule_warm_restart():
    """``cycle_start`` restarts the warm-up and the cosine: peak after the warm-up, ``lr_min`` at
    ``steps``, and the steps before the restart untouched."""
    from gan._training import lr_at as _lr_at

    plain = EdgeTrainConfig(steps=1000, warmup=100, lr=1e-3, lr_min=1e-5)
    again = dataclasses.replace(plain, steps=2000, cycle_start=1000)
    assert _lr_at(plain, 99) == pytest.approx(1e-3)
    assert _lr_at(plain, 1000) == pytest.approx(1e-5)
    assert _lr_at(again, 1000) == pytest.approx(1e-5)  # the first step of the new warm-up
    assert _lr_at(again, 1099) == pytest.approx(1e-3)
    assert _lr_at(again, 1550) == pytest.approx(0.5 * (1e-3 + 1e-5))
    assert _lr_at(again, 2000) == pytest.approx(1e-5)
    assert all(_lr_at(again, s) > _lr_at(again, s + 1) for s in range(1100, 1999))


def test_checkpoint_round_trip_and_bad_files(tmp_path):
    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4).eval()
    p = save_edges(tmp_path / "e.pt", net, extra={"note": "test"})
    back, meta = load_edges(p)
    x = torch.rand(1, 3, 24, 24)
    with torch.no_grad():
        assert torch.allclose(net(x)[-1], back(x)[-1], atol=1e-5)
    assert meta["note"] == "test"
    with pytest.raises(CheckpointError, match="not found"):
        load_edges(tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="junk.pt"):
        load_edges(tmp_path / "junk.pt")
    torch.save({"format": "something-else"}, tmp_path / "foreign.pt")
    with pytest.raises(CheckpointError, match="not a sketchify"):
        load_edges(tmp_path / "foreign.pt")
    blob = torch.load(p, weights_only=True)
    blob["arch"]["width"] = 8
    torch.save(blob, tmp_path / "mismatch.pt")
    with pytest.raises(CheckpointError, match="does not match"):
        load_edges(tmp_path / "mismatch.pt")


# --- the tone head on the shared encoder


def _toy_pairs(n=3, h=40, w=48):
    """Photos whose 'artist' tone is a fixed function of the photo (a dark disc is shaded)."""
    from gan import Pair

    rng = np.random.default_rng(0)
    out = []
    yy, xx = np.mgrid[:h, :w]
    for i in range(n):
        cy, cx, r = rng.uniform(12, h - 12), rng.uniform(12, w - 12), rng.uniform(6, 10)
        disc = ((yy - cy) ** 2 + (xx - cx) ** 2 < r * r).astype(np.float32)
        photo = np.repeat((0.85 - 0.6 * disc)[..., None], 3, 2).astype(np.float32)
        out.append(Pair(photo, tone=(0.7 * disc).astype(np.float32), name=f"toy{i}"))
    return out


def test_tone_head_shares_the_encoder_and_round_trips(tmp_path):
    from gan import EdgeDetector, ToneDecoder, predict_edges, predict_sketch

    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4).eval()
    x = torch.rand(2, 3, 29, 35)
    with torch.no_grad():
        plain = net(x)[-1]
        with pytest.raises(ValueError, match="no tone head"):
            net.sketch(x)
        head = net.add_tone_head(width=6)
        assert isinstance(head, ToneDecoder) and head.channels == (4, 8, 16, 16)
        edge, tone = net.sketch(x)
    assert edge.shape == tone.shape == (2, 1, 29, 35)
    assert torch.equal(edge, plain)  # the head does not change the outline
    p = save_edges(tmp_path / "et.pt", net)
    back, meta = load_edges(p)
    assert meta["arch"]["tone_width"] == 6 and back.tone_head is not None
    with torch.no_grad():
        e2, t2 = back.sketch(x)
    assert torch.allclose(tone, t2, atol=1e-5) and torch.allclose(edge, e2, atol=1e-5)
    img = np.random.default_rng(1).random((26, 31, 3)).astype(np.float32)
    for scales in [(1.0,), (0.5, 1.0, 1.5), (0.5,)]:
        prob, tn = predict_sketch(back, img, scales)
        assert prob.shape == tn.shape == (26, 31) and tn.dtype == np.float32
        assert np.abs(prob - predict_edges(back, img, scales)).max() < 1e-5
    det = EdgeDetector(p)
    assert det.has_tone and det.sketch(img)[1].shape == (26, 31)
    no_tone = EdgeDetector(save_edges(tmp_path / "e.pt", PiDiNet(width=4, dil=4)))
    assert not no_tone.has_tone
    with pytest.raises(ValueError, match="no tone head"):
        no_tone.sketch(img)


def test_train_tone_fits_while_the_outline_stays_frozen(tmp_path):
    from gan import ToneTrainConfig, train_tone

    torch.manual_seed(0)
    src = save_edges(tmp_path / "e.pt", PiDiNet(width=4, dil=4))
    cfg = ToneTrainConfig(edges=str(src), out=str(tmp_path / "et.pt"), steps=120, batch=3, crop=32,
                          lr=5e-3, width=6)
    run = train_tone(cfg, progress=False, pairs=_toy_pairs())
    assert run["last_l1"] < 0.5 * run["first_l1"], (run["first_l1"], run["last_l1"])
    before, _ = load_edges(src, fold=False)
    after, meta = load_edges(tmp_path / "et.pt", fold=False)
    for k, v in before.state_dict().items():
        assert torch.equal(v, after.state_dict()[k]), k
    assert meta["tone"]["config"]["steps"] == 120
    with pytest.raises(ValueError, match="steps"):
        ToneTrainConfig(edges="x", out="y", steps=0)


@pytest.mark.parametrize("dil", [4, 0])
@pytest.mark.parametrize("conv, width, new_conv", [("depthwise", 4, "dense"), ("depthwise", 7, "dense"),
                                                   ("depthwise", 7, "depthwise"), ("dense", 7, "dense")])
def test_grown_network_computes_the_same_function(dil, conv, width, new_conv):
    """Net2Net growth: wider and/or dense, every output (sides and fused) unchanged."""
    from gan import grow_pidinet
    from gan.edges import count_parameters

    torch.manual_seed(0)
    small = PiDiNet(width=4, dil=dil, conv=conv).eval()
    big = grow_pidinet(small, width=width, conv=new_conv, seed=3).eval()
    assert big.width == width and big.conv == new_conv
    assert count_parameters(big) > count_parameters(small)
    x = torch.rand(2, 3, 29, 35)
    with torch.no_grad():
        for a, b in zip(small(x), big(x)):
            scale = float(a.abs().max())
            assert torch.allclose(a, b, rtol=1e-4, atol=1e-4 * scale), float((a - b).abs().max())


def test_grown_dense_network_learns_off_the_diagonal():
    """The zero off-diagonal filters of a depthwise->dense growth get gradients (new capacity
    that training uses), and noise breaks the symmetry of copied channels."""
    from gan import grow_pidinet

    torch.manual_seed(0)
    small = PiDiNet(width=4, dil=4)
    big = grow_pidinet(small, conv="dense")
    w = big.blocks[0].pdc.weight
    off = ~torch.eye(4, dtype=torch.bool)
    assert float(w.detach()[off].abs().max()) == 0.0
    aug = EdgeAugmenter(_toy_data(), crop=32, scale_min=1.0, scale_max=1.0, rotations=1, n_scales=1)
    x, t, v = aug.batch(2, np.random.default_rng(0))
    edge_loss(big(x), t, v, EdgeTrainConfig())["loss"].backward()
    assert float(w.grad[off].abs().max()) > 0
    wide = grow_pidinet(small, width=6, noise=0.05, seed=1)
    copies = wide.stem.weight[4:]  # channels 4, 5 copy two of the first four
    assert not any(torch.allclose(c, o) for c in copies for o in wide.stem.weight[:4])


def test_grow_bad_arguments_and_train_start(tmp_path):
    from gan import grow_pidinet
    from gan.edges.edge_trainer import _grown_start

    torch.manual_seed(0)
    small = PiDiNet(width=4, dil=4, conv="dense")
    with pytest.raises(ValueError, match="only grow"):
        grow_pidinet(small, width=3)
    with pytest.raises(ValueError, match="depthwise"):
        grow_pidinet(small, conv="depthwise")
    p = save_edges(tmp_path / "small.pt", small.eval())
    net = _grown_start(EdgeTrainConfig(init=str(p), width=6, dil=4, conv="dense")).eval()
    x = torch.rand(1, 3, 24, 24)
    with torch.no_grad():
        assert torch.allclose(small(x)[-1], net(x)[-1], atol=1e-4)
    with pytest.raises(ValueError, match="dil"):
        _grown_start(EdgeTrainConfig(init=str(p), width=6, dil=8, conv="dense"))
    # wider and one stage deeper in one start (width first, then the stage)
    deep = _grown_start(EdgeTrainConfig(init=str(p), width=6, dil=4, conv="dense", stages=5)).eval()
    with torch.no_grad():
        assert deep.stages == 5 and torch.allclose(small(x)[-1], deep(x)[-1], atol=1e-4)


def test_soft_bce_balances_and_ignores_invalid_pixels():
    """The distillation loss: by hand on a 2x2 map, and pixels with valid == 0 change nothing."""
    from gan.edges import soft_bce

    logit = torch.tensor([[[[2.0, -1.0], [0.5, -3.0]]]])
    soft = torch.tensor([[[[0.9, 0.1], [0.5, 0.0]]]])
    n_pos, n_neg = float(soft.sum()), float((1 - soft).sum())
    wp, wn = n_neg / 4, n_pos / 4
    p = torch.sigmoid(logit)
    per = -(wp * soft * torch.log(p) + wn * (1 - soft) * torch.log(1 - p))
    expect = per.sum() / (wp * soft + wn * (1 - soft)).sum()
    assert torch.allclose(soft_bce(logit, soft), expect, atol=1e-6)
    valid = torch.tensor([[[[1.0, 1.0], [1.0, 0.0]]]])
    wild = logit.clone()
    wild[..., 1, 1] = 50.0  # a confident wrong answer where nothing is valid
    a, b = soft_bce(logit, soft, valid), soft_bce(wild, soft, valid)
    assert torch.allclose(a, b) and torch.isfinite(a)
    # matching the teacher exactly beats any other map
    assert float(soft_bce(torch.logit(soft.clamp(1e-4, 1 - 1e-4)), soft)) < float(soft_bce(logit, soft))


def test_teacher_maps_follow_the_photo_through_the_augmentation():
    """A teacher map equal to the photo's red channel stays equal to it after every crop,
    scale, rotation and flip (the same warp; both bilinear), up to 8-bit rounding."""
    data = _toy_data()
    red = [img[..., 0].astype(np.float32) / 255.0 for img, _ in data]
    aug = EdgeAugmenter(data, crop=32, scale_min=0.5, scale_max=1.5, rotations=16, teachers=red)
    x, t, v, k = aug.batch(8, np.random.default_rng(3))
    assert k.shape == t.shape and float(k.min()) >= 0 and float(k.max()) <= 1
    inside = v.bool()
    assert float((k - x[:, :1]).abs()[inside].max()) <= 2.5 / 255
    with pytest.raises(ValueError, match="teacher"):
        EdgeAugmenter(data, crop=32, scale_min=1, scale_max=1, rotations=1, teachers=red[:1])


def _write_bsds(root):
    """A BSDS500-layout root (train and val) of two toy photos with their annotators."""
    import cv2
    from scipy.io import savemat

    for split in ("train", "val"):
        (root / "images" / split).mkdir(parents=True)
        (root / "groundTruth" / split).mkdir(parents=True)
        for i, (img, anns) in enumerate(_toy_data()[:2]):
            cv2.imwrite(str(root / "images" / split / f"{i}.jpg"), img[..., ::-1])
            gt = np.empty((1, len(anns)), dtype=object)
            for j, a in enumerate(anns):
                gt[0, j] = {"Boundaries": a.astype(np.uint8)}
            savemat(str(root / "groundTruth" / split / f"{i}.mat"), {"groundTruth": gt})
    return root


def test_distillation_run_resumes_with_its_cached_teacher_maps(tmp_path):
    """train_edges --teacher: the teacher maps are computed once and cached, the log carries
    the distillation term, and a bad --teacher-scales is refused."""
    from gan import train_edges

    root = _write_bsds(tmp_path / "bsds")
    torch.manual_seed(0)
    teacher = save_edges(tmp_path / "teacher.pt", PiDiNet(width=4, dil=4).eval())
    cfg = EdgeTrainConfig(bsds=str(root), out=str(tmp_path / "run"), width=4, dil=4, crop=32, batch=2,
                          steps=2, save_every=1, eval_every=100, teacher=str(teacher), teacher_scales="0.5,1")
    rec = train_edges(cfg, progress=False)
    assert rec["step"] == 2 and rec["distill"] > 0
    cache = tmp_path / "run" / "teacher_maps.npz"
    stamp = cache.stat().st_mtime_ns
    train_edges(dataclasses.replace(cfg, steps=3), progress=False)
    assert cache.stat().st_mtime_ns == stamp  # reused, not recomputed
    with pytest.raises(ValueError, match="teacher"):
        EdgeTrainConfig(teacher=str(teacher), teacher_scales="0.5,x")
    with pytest.raises(ValueError, match="teacher"):
        EdgeTrainConfig(teacher=str(teacher), teacher_scales="9")


def _write_synth(root, n=3):
    """A gan.synth-style folder: photos/, outline/ and tone/ (ink: dark = line) of toy boxes."""
    import cv2

    for sub in ("photos", "outline", "tone"):
        (root / sub).mkdir(parents=True)
    for i, (img, anns) in enumerate(_toy_data(n, seed=5)):
        cv2.imwrite(str(root / "photos" / f"{i:05d}.png"), img[..., ::-1])
        cv2.imwrite(str(root / "outline" / f"{i:05d}.png"), (255 * (1 - anns[0])).astype(np.uint8))
        cv2.imwrite(str(root / "tone" / f"{i:05d}.png"), img[..., 0])


def test_synthetic_renders_load_as_one_exact_annotator_and_mix_into_batches(tmp_path):
    from gan.edges import load_synth_edges, mixed_batch

    _write_synth(tmp_path / "s")
    data = load_synth_edges(tmp_path / "s")
    assert len(data) == 3
    img, anns = data[0]
    assert img.shape == (48, 56, 3) and len(anns) == 1
    np.testing.assert_array_equal(anns[0], _toy_data(3, seed=5)[0][1][0])  # the ink lines, exactly
    bsds = EdgeAugmenter(_toy_data(), crop=32, scale_min=1, scale_max=1, rotations=1)
    synth = EdgeAugmenter(data, crop=32, scale_min=1, scale_max=1, rotations=1)
    x, t, v = mixed_batch([bsds, synth], [0.5, 0.5], 8, np.random.default_rng(0))
    assert x.shape == (8, 3, 32, 32) and t.shape == v.shape == (8, 1, 32, 32)
    # fraction 1: every crop is synthetic, so every consensus value is 0 or 1 (one annotator)
    _, t1, _ = mixed_batch([bsds, synth], [0.0, 1.0], 8, np.random.default_rng(0))
    assert set(np.unique(t1.numpy())) <= {0.0, 1.0}
    # bad folders get clear errors
    with pytest.raises(FileNotFoundError, match="not a folder"):
        load_synth_edges(tmp_path / "missing")
    for sub in ("photos", "outline", "tone"):
        (tmp_path / "e" / sub).mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match="gan.synth"):
        load_synth_edges(tmp_path / "e")
    for sub in ("photos", "outline", "tone"):
        (tmp_path / "e" / sub / "00000.png").write_bytes(b"not a png")
    with pytest.raises(ValueError, match="cannot read image"):
        load_synth_edges(tmp_path / "e")


def test_synthetic_mix_in_a_training_run_and_bad_settings(tmp_path):
    from gan import train_edges

    root = _write_bsds(tmp_path / "bsds")
    _write_synth(tmp_path / "s")
    cfg = EdgeTrainConfig(bsds=str(root), out=str(tmp_path / "run"), width=4, dil=4, crop=32, batch=4,
                          steps=2, save_every=1, eval_every=100, synth=str(tmp_path / "s"), synth_frac=0.5)
    rec = train_edges(cfg, progress=False)
    assert rec["step"] == 2 and np.isfinite(rec["loss"])
    with pytest.raises(ValueError, match="synth_frac"):
        EdgeTrainConfig(synth_frac=1.5)
    with pytest.raises(ValueError, match="do not combine"):
        EdgeTrainConfig(synth="x", teacher="y")


def test_train_tone_adds_the_synthetic_renders(tmp_path):
    from gan import ToneTrainConfig, train_tone

    _write_synth(tmp_path / "s", n=3)
    torch.manual_seed(0)
    src = save_edges(tmp_path / "e.pt", PiDiNet(width=4, dil=4))
    cfg = ToneTrainConfig(edges=str(src), out=str(tmp_path / "et.pt"), steps=3, batch=2, crop=32, width=6,
                          synth=str(tmp_path / "s"), synth_n=2)
    run = train_tone(cfg, progress=False, pairs=_toy_pairs())
    assert run["n_pairs"] == len(_toy_pairs()) + 2
    with pytest.raises(ValueError, match="synth_n"):
        ToneTrainConfig(edges="x", out="y", synth_n=0)


def test_eval_edges_ensemble_averages_the_models_maps(tmp_path, monkeypatch):
    """python -m gan.eval_edges --model A B writes the mean of A's and B's maps (each at every
    scale) and names both models in its summary."""
    import json
    from pathlib import Path

    import cv2

    from gan import eval_edges
    from gan.edges import write_val_maps

    root = _write_bsds(tmp_path / "bsds")
    torch.manual_seed(0)
    a, b = PiDiNet(width=4, dil=4).eval(), PiDiNet(width=4, dil=4).eval()
    with torch.no_grad():
        b.fuse.bias.add_(2.0)  # a brighter map than a's, so the mean differs from both
    pa, pb = save_edges(tmp_path / "a.pt", a), save_edges(tmp_path / "b.pt", b)
    names = ["0", "1"]
    for tag, nets in (("a", [a]), ("b", [b]), ("ab", [a, b])):
        write_val_maps(nets, root, "val", names, tmp_path / tag, scales=(1.0, 0.5))
    for n in names:
        ma, mb, mab = (cv2.imread(str(tmp_path / t / f"{n}.png"), 0).astype(float) for t in ("a", "b", "ab"))
        assert np.abs(mb - ma).mean() > 5  # the two models really differ
        assert np.abs(mab - (ma + mb) / 2).max() <= 1.0  # 8-bit rounding of the mean
    with pytest.raises(ValueError, match="at least one"):
        write_val_maps([], root, "val", names, tmp_path / "none")
    seen = {}
    monkeypatch.setattr("gan.edges.bsds.score_maps",
                        lambda d, *args, **kw: seen.setdefault("maps", sorted(p.name for p in Path(d).glob("*.png")))
                        and {"ODS": 0.5, "OIS": 0.5, "AP": 0.5, "n": 2, "thresholds": 2})
    assert eval_edges.main(["--model", str(pa), str(pb), "--bsds", str(root), "--thresholds", "2", "--nproc", "1",
                            "--threads", "1", "--out", str(tmp_path / "ev")]) == 0
    assert seen["maps"] == ["0.png", "1.png"]
    summary = json.loads((tmp_path / "ev" / "summary.json").read_text())
    assert summary["model"] == [str(pa), str(pb)] and len(summary["step"]) == 2
    write_val_maps([a, b], root, "val", names, tmp_path / "ab1")  # what the CLI should have written
    for n in names:
        got, want = (cv2.imread(str(tmp_path / d / f"{n}.png"), 0) for d in ("ev/maps", "ab1"))
        assert np.array_equal(got, want)


@pytest.mark.parametrize("conv", ["depthwise", "dense"])
def test_fifth_stage_grows_without_changing_the_map(tmp_path, conv):
    """grow_pidinet(stages=5) adds a stride-16 stage whose side output starts with fusion
    weight 0: the fused map is unchanged, there is one more side output, the new stage trains
    (its parameters get gradients), folding still matches, and the checkpoint round-trips."""
    from gan import grow_pidinet
    from gan.edges import count_parameters

    torch.manual_seed(0)
    small = PiDiNet(width=4, dil=4, conv=conv).eval()
    big = grow_pidinet(small, stages=5).eval()
    x = torch.rand(1, 3, 48, 64)
    with torch.no_grad():
        a, b = small(x), big(x)
    assert len(a) == 5 and len(b) == 6 and all(o.shape == (1, 1, 48, 64) for o in b)
    assert torch.allclose(a[-1], b[-1], atol=1e-6)
    assert count_parameters(big) > count_parameters(small)
    assert float(b[4].abs().sum()) > 0  # the new side output is a real map
    big.train()
    sum(o.mean() for o in big(x)).backward()
    assert float(big.blocks[-1].pw.weight.grad.abs().sum()) > 0 and float(big.fuse.weight.grad[0, 4].abs()) > 0
    big.eval()
    folded = copy.deepcopy(big).fold()
    assert torch.allclose(folded(x)[-1], b[-1], atol=1e-5)
    net, meta = load_edges(save_edges(tmp_path / "e.pt", big), fold=False)
    assert net.stages == 5 and meta["arch"]["stages"] == 5 and torch.allclose(net(x)[-1], b[-1], atol=1e-6)
    wide = grow_pidinet(big, width=6)  # a 5-stage network grows in width too
    assert torch.allclose(wide.eval()(x)[-1], b[-1], atol=1e-5)
    with pytest.raises(ValueError, match="stages"):
        PiDiNet(width=4, stages=3)
    with pytest.raises(ValueError, match="stages can only grow"):
        grow_pidinet(big, stages=4)
    with pytest.raises(ValueError, match="two calls"):
        grow_pidinet(small, stages=5, width=6)
    # a network with a tone head grows without it (the head reads the old encoder), and the
    # seeded initialisation of the new stage leaves the global random stream alone
    small.add_tone_head(4)
    torch.manual_seed(5)
    want = torch.rand(3)
    torch.manual_seed(5)
    toned = grow_pidinet(small, stages=5)
    assert torch.equal(torch.rand(3), want) and toned.tone_head is None
    with pytest.raises(ValueError, match="stages"):
        EdgeTrainConfig(bsds="x", stages=6)


def test_context_modules_from_a_later_stage(tmp_path):
    """``context_from``: the stages before it have a plain side over their own channels; the
    shape round-trips through a checkpoint, a training run and its --init start; a stage that
    does not exist is refused."""
    from gan import train_edges
    from gan.edges.edge_trainer import _grown_start

    torch.manual_seed(0)
    net = PiDiNet(width=4, dil=4, context_from=2).eval()
    assert [isinstance(m, torch.nn.Identity) for m in net.ctx] == [True, True, False, False]
    assert [s.in_channels for s in net.side] == [4, 8, 4, 4]
    full = PiDiNet(width=4, dil=4).eval()
    assert sum(p.numel() for p in net.parameters()) < sum(p.numel() for p in full.parameters())
    x = torch.rand(1, 3, 30, 42)
    with torch.no_grad():
        outs = net(x)
    assert len(outs) == 5 and all(o.shape == (1, 1, 30, 42) for o in outs)
    p = save_edges(tmp_path / "k2.pt", net)
    back, meta = load_edges(p)
    assert meta["arch"]["context_from"] == 2 and back.context_from == 2
    with torch.no_grad():
        assert torch.allclose(back(x)[-1], outs[-1], atol=1e-5)  # folded: the same function
    assert "context_from" not in load_edges(save_edges(tmp_path / "k0.pt", full))[1]["arch"]
    assert PiDiNet(width=4, dil=0, context_from=2).context_from == 0  # no modules at all
    for bad in (-1, 4):
        with pytest.raises(ValueError, match="context_from"):
            PiDiNet(width=4, dil=4, context_from=bad)
    # a run of this shape, and a run started from it (the upright fine-tune's --init)
    root = _write_bsds(tmp_path / "bsds")
    cfg = EdgeTrainConfig(bsds=str(root), out=str(tmp_path / "run"), width=4, dil=4, context_from=1, crop=32,
                          batch=2, steps=2, save_every=1, eval_every=100)
    assert train_edges(cfg, progress=False)["step"] == 2
    trained, _ = load_edges(tmp_path / "run" / "last.pt")
    assert trained.context_from == 1
    start = _grown_start(dataclasses.replace(cfg, init=str(tmp_path / "run" / "last.pt"))).eval()
    with torch.no_grad():
        assert torch.equal(start(x)[-1], load_edges(tmp_path / "run" / "last.pt", fold=False)[0](x)[-1])
    with pytest.raises(ValueError, match="context"):
        _grown_start(dataclasses.replace(cfg, init=str(tmp_path / "run" / "last.pt"), context_from=0))
