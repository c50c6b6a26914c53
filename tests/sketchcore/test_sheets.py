"""Contact sheets stay bounded whatever the tiles' shapes (a 1x5000 strip once grew to 24 GB)."""

import numpy as np
import pytest

from sketchcore import contact_sheet, stack_rows


@pytest.mark.parametrize("shape", [(1, 5000, 3), (5000, 1), (3, 3, 3), (200, 300, 3)])
def test_every_tile_fits_its_cell(shape):
    sheet = contact_sheet([np.ones(shape, np.float32), np.zeros((60, 80), np.float32)], ["a", "b"],
                          height=100, max_aspect=4.0)
    assert sheet.shape[0] == 128 and sheet.shape[2] == 3
    assert sheet.shape[1] <= 2 * 400 + 3 * 8  # two cells of at most 4 x height, three gaps
    assert sheet.dtype == np.float32 and 0 <= sheet.min() and sheet.max() <= 1


def test_rows_stack_to_the_widest():
    a = contact_sheet([np.ones((10, 10, 3), np.float32)], ["x"], height=20)
    b = contact_sheet([np.ones((10, 40, 3), np.float32)] * 2, ["y", "z"], height=20)
    s = stack_rows([a, b])
    assert s.shape[1] == max(a.shape[1], b.shape[1]) and s.shape[0] == a.shape[0] + b.shape[0] + 16


def test_bad_sheet_arguments():
    with pytest.raises(ValueError, match="height"):
        contact_sheet([np.ones((4, 4, 3), np.float32)], ["x"], height=2)
