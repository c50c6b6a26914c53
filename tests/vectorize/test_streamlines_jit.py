"""The compiled streamline tracer (vectorize._streamlines_jit) gives the streamlines of the same
code run as plain Python (``NUMBA_DISABLE_JIT=1``), to the bit."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

pytest.importorskip("numba")

CODE = """
import sys, numpy as np, cv2
from vectorize import streamline_hatch
rng = np.random.default_rng(7)
out = []
for h, w, kw in ((36, 50, dict(spacing=2.0)), (30, 44, dict(spacing=1.2, step=1.0, families=1)),
                 (44, 34, dict(spacing=3.0, step=0.3, rng=2))):
    tone = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), 4)
    tone = (tone - tone.min()) / np.ptp(tone)
    ang = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), 6) * 12
    flow = np.stack([np.cos(ang), np.sin(ang)], -1).astype(np.float32)
    flow[: h // 3] = 0  # the 45 degree fallback
    region = rng.random((h, w)) > 0.05
    s = streamline_hatch(tone, flow, region=region, **kw)
    out.append(s.control.tobytes().hex() + str(s.meta["streamlines"]))
sys.stdout.write("|".join(out))
"""


def test_compiled_tracer_is_the_plain_python_one():
    runs = []
    for disable in ("0", "1"):
        env = {**os.environ, "NUMBA_DISABLE_JIT": disable}
        r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        runs.append(r.stdout)
    assert len(runs[0]) > 1000 and runs[0] == runs[1]
