"""The fit's compiled closest-point search gives numpy's bits (vectorize._fit_jit), and a fit
gives the same curves whichever of the two runs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("numba")

from vectorize import bezier  # noqa: E402
from vectorize._fit_jit import closest_t_ranges  # noqa: E402


@pytest.mark.parametrize("seed", range(3))
def test_compiled_closest_t_is_numpys_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    S, N = 300, 4000
    ctrl = rng.normal(0, 20, (S, 3, 2))
    ctrl[:5] = ctrl[:5, :1]  # degenerate curves: all three points the same
    seg = np.sort(rng.integers(0, S, N))
    pts = rng.normal(0, 20, (N, 2))
    for t, steps in ((None, 3), (rng.random(N), 2), (None, 0), (rng.random(N), 5)):
        ours = closest_t_ranges(ctrl, seg, pts, t, steps=steps)
        assert np.array_equal(ours, bezier.closest_t_np(ctrl[seg], pts, t, steps=steps))


def test_a_fit_is_the_same_with_and_without_the_kernel():
    """Two processes, one with numba kept out: the same control points to the bit."""
    code = ("import sys, numpy as np; {block}"
            "from vectorize import fit_paths, trace_paths; "
            "y, x = np.mgrid[0:200, 0:300]; ink = np.zeros((200, 300), np.float32); "
            "[ink.__setitem__(np.abs(np.hypot(y - 100, x - 40 - 25 * k) - 14 - k % 4) < 1.2, 1) for k in range(9)]; "
            "s = fit_paths(trace_paths(ink)); sys.stdout.write(s.control.tobytes().hex())")
    out = []
    for block in ("import numba, vectorize._fit_jit; ", "sys.modules['numba'] = None; "):
        r = subprocess.run([sys.executable, "-c", code.format(block=block)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out.append(r.stdout)
    assert out[0] and out[0] == out[1]
