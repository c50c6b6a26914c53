import numpy as np
import pytest

from evaluation.cufs import edge_f, score_pairs, ssim


def _square(shift=0):
    a = np.ones((64, 64), np.float32)
    a[16:48, 16 + shift : 48 + shift] = 0.2
    return a


def test_ssim_known_values():
    a = _square()
    assert ssim(a, a) == pytest.approx(1.0)
    assert ssim(a, 1 - a) < 0


def test_edge_f_known_values():
    a = _square()
    assert edge_f(a, a) == pytest.approx(1.0)
    assert edge_f(a, _square(1)) == pytest.approx(1.0)  # within the 2 px tolerance
    assert edge_f(a, _square(6), tol=2) < 0.6  # the vertical sides no longer match
    blank = np.ones((32, 32), np.float32)
    assert edge_f(blank, blank) == 1.0 and edge_f(a, np.ones_like(a)) == 0.0


def test_score_pairs_schema():
    sk = _square()
    photo = np.repeat(sk[..., None], 3, axis=2)
    res = score_pairs({"same": lambda p: p[..., 0], "paper": lambda p: np.ones(p.shape[:2], np.float32)},
                      [("a", photo, sk), ("b", photo, sk)])
    assert set(res) == {"same", "paper"}
    assert res["same"]["ssim"] == pytest.approx(1.0) and res["same"]["n"] == 2
    assert res["paper"]["edge_f"] == 0.0
    assert {"ssim", "edge_f", "seconds_per_image", "n"} <= set(res["paper"])
