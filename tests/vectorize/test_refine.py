import numpy as np
import pytest

pytest.importorskip("torch")

import vectorize  # noqa: E402
from vectorize import RefineParams, StrokeSet, refine  # noqa: E402


def test_refine_moves_stroke_onto_target():
    target = np.zeros((40, 40), np.float32)
    target[19:22, 5:35] = 1.0  # a horizontal line at y = 20.5
    s = StrokeSet(np.array([[[6.0, 16.0], [20.0, 16.0], [34.0, 16.0]]]), radius=[[1.5, 1.5]])
    out, hist = refine(s, target, RefineParams(steps=60, lr=0.3, prune_below=0), return_history=True)
    assert hist[-1] < hist[0] * 0.6
    assert abs(float(out.control[:, :, 1].mean()) - 20.5) < 1.5


def test_refine_prunes_strokes_on_paper():
    target = np.zeros((30, 30), np.float32)
    target[14:17, 3:27] = 1
    s = StrokeSet(np.array([[[4.0, 15.5], [15, 15.5], [26, 15.5]], [[4.0, 3], [15, 3], [26, 3]]]),
                  radius=[[1.5, 1.5], [1.5, 1.5]])
    out = refine(s, target, RefineParams(steps=2))
    assert len(out) == 1


def test_refine_noop_and_bad():
    s = StrokeSet.empty()
    assert len(refine(s, np.zeros((5, 5), np.float32))) == 0
    with pytest.raises(ValueError):
        RefineParams(steps=-1)
    with pytest.raises(ValueError):
        refine(StrokeSet(np.zeros((1, 3, 2))), np.zeros((5, 5, 3), np.float32))


def test_vectorize_with_refinement(line_art):
    a = vectorize.vectorize_ink(line_art, refine_steps=5)
    assert len(a) > 0
