import numpy as np
import pytest

import filters


def test_tone_map_levels():
    ramp = np.tile(np.linspace(0, 1, 200, dtype=np.float32), (10, 1))
    t = filters.tone_map(ramp, levels=3, softness=0, smoothing="none")
    assert set(np.round(np.unique(t), 4)) == {0.0, 0.5, 1.0}
    assert t[0, 0] == 1.0 and t[0, -1] == 0.0  # dark photo = much ink


def test_tone_map_soft_is_monotone_and_continuous():
    ramp = np.tile(np.linspace(0, 1, 500, dtype=np.float32), (4, 1))
    t = filters.tone_map(ramp, levels=4, softness=0.2, smoothing="none")[0]
    assert np.all(np.diff(t) <= 1e-6)
    assert np.max(np.abs(np.diff(t))) < 0.05


@pytest.mark.parametrize("smoothing", ["guided", "bilateral"])
def test_tone_map_edge_preserving(smoothing):
    img = np.ones((40, 40), np.float32) * 0.9
    img[:, 20:] = 0.1
    t = filters.tone_map(img, smoothing=smoothing, levels=0, radius=6)
    assert t[20, 17] < 0.2 and t[20, 22] > 0.8  # the step survives smoothing


def test_guided_filter_constant():
    a = np.full((20, 20), 0.3, np.float32)
    np.testing.assert_allclose(filters.guided_filter(a, a), a, atol=1e-5)


@pytest.mark.parametrize("kw", [dict(levels=1), dict(smoothing="median"), dict(gamma=0), dict(radius=0)])
def test_tone_map_bad(kw):
    with pytest.raises(ValueError):
        filters.tone_map(np.zeros((8, 8), np.float32), **kw)


def test_pencil_tone_histogram():
    p = filters.pencil_tone_histogram()
    assert p.shape == (256,) and p.sum() == pytest.approx(1.0)
    assert p[255] > p[200]  # the bright Laplacian peak at white
    with pytest.raises(ValueError):
        filters.pencil_tone_histogram(weights=(1, -1, 1))


def test_pencil_texture_reproducible():
    a = filters.pencil_texture((50, 60), rng=3)
    b = filters.pencil_texture((50, 60), rng=3)
    c = filters.pencil_texture((50, 60), rng=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert 0 < a.min() and a.max() < 1
    # streaks: neighbours along the hatching direction correlate more than across it
    t = filters.pencil_texture((200, 200), rng=0, angle=0.0) - 0.5
    along = np.mean(t[:, 1:] * t[:, :-1])
    across = np.mean(t[1:, :] * t[:-1, :])
    assert along > across


def test_pencil_line_kernels():
    from filters._pencil import line_kernels

    ks = line_kernels(9, 4)
    assert len(ks) == 4 and all(k.shape == (9, 9) for k in ks)
    assert all(abs(k.sum() - 1) < 1e-5 for k in ks)
    assert ks[0][4].sum() > 0.9  # direction 0 is the horizontal line


def test_pencil_dark_region_gets_tone(square):
    ink, strokes, tone = filters.pencil(square, return_parts=True)
    assert tone[32, 32] > tone[3, 3]
    assert strokes[16, 32] > strokes[32, 32]
    assert ink[32, 32] > 0.3 and ink[3, 3] < 0.3


def test_pencil_reproducible(photo):
    np.testing.assert_array_equal(filters.pencil(photo, rng=1), filters.pencil(photo, rng=1))


@pytest.mark.parametrize("kw", [dict(kernel_fraction=0), dict(directions=1), dict(texture_lambda=0)])
def test_pencil_bad(square, kw):
    with pytest.raises(ValueError):
        filters.pencil(square, **kw)


_DETERMINISM_SCRIPT = r"""
import hashlib, sys
import numpy as np
sys.path.insert(0, {root!r})
import sketchify

rng = np.random.default_rng(7)
h, w = 64, 80
y, x = np.mgrid[0:h, 0:w].astype(np.float32)
img = np.stack([0.6 + 0.3 * x / w, 0.5 + 0.2 * y / h, 0.7 * np.ones((h, w))], -1)
img[10:40, 10:40] *= 0.3
img = np.clip(img + 0.05 * rng.standard_normal(img.shape), 0, 1).astype(np.float32)
keep = []
digests = []
for i in range(3):
    keep.append(np.empty(20480 + 16 * i + 8, np.uint8))  # shift the heap: new buffer alignments
    keep.append(np.empty(40 + 24 * i, np.uint8))
    ink = sketchify.sketch(img, style="pencil").ink
    digests.append(hashlib.sha256(ink.tobytes()).hexdigest())
print(" ".join(digests))
"""


def _seeded_photo():
    rng = np.random.default_rng(7)
    h, w = 64, 80
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    img = np.stack([0.6 + 0.3 * x / w, 0.5 + 0.2 * y / h, 0.7 * np.ones((h, w))], -1)
    img[10:40, 10:40] *= 0.3
    return np.clip(img + 0.05 * rng.standard_normal(img.shape), 0, 1).astype(np.float32)


def test_pencil_is_bit_identical_across_calls_and_processes():
    """The pencil style used to differ by a few grey levels between calls (the first call in
    a process differed from later ones): cv2.magnitude's IPP code rounds differently with the
    alignment of its buffers. Now every step is alignment- and thread-count-independent."""
    import hashlib
    import os
    import subprocess
    import sys
    from pathlib import Path

    import sketchify

    img = _seeded_photo()
    keep, parts, inks = [], [], []
    for i in range(3):
        keep.append(np.empty(20480 + 16 * i + 8, np.uint8))  # perturb the heap between calls
        keep.append(np.empty(40 + 24 * i, np.uint8))
        parts.append(filters.pencil(img, rng=0, return_parts=True))
        inks.append(sketchify.sketch(img, style="pencil").ink)
    for p in parts[1:]:
        for a, b in zip(p, parts[0]):
            np.testing.assert_array_equal(a, b)
    for ink in inks[1:]:
        np.testing.assert_array_equal(ink, inks[0])
    np.testing.assert_array_equal(inks[0], np.clip(parts[0][0], 0, 1))

    # a fresh process (its first call, other thread settings) gives the same bytes
    root = str(Path(__file__).resolve().parents[2])
    want = hashlib.sha256(inks[0].tobytes()).hexdigest()
    for threads in ("1", "2"):
        env = {**os.environ, "OMP_NUM_THREADS": threads, "OPENBLAS_NUM_THREADS": threads}
        out = subprocess.run([sys.executable, "-c", _DETERMINISM_SCRIPT.format(root=root)], env=env,
                             capture_output=True, text=True, timeout=120, check=True)
        assert out.stdout.split() == [want] * 3, out.stderr[-2000:]


def test_reproducible_cg_solves_the_system():
    import scipy.sparse as sp

    from filters._pencil import _pcg

    a = sp.diags([4.0] * 5) + sp.diags([1.0] * 4, 1) + sp.diags([1.0] * 4, -1)
    b = np.arange(1.0, 6.0)
    x = _pcg(a.tocsr(), b, np.zeros(5), 1.0 / a.diagonal(), rtol=1e-12, maxiter=50)
    np.testing.assert_allclose(a @ x, b, rtol=1e-9)
