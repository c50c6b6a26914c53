import numpy as np
import pytest



def test_check_gray_is_check_image_then_as_gray():
    from sketchcore.checks import as_gray, check_gray, check_image

    rng = np.random.default_rng(3)
    rgb = rng.random((9, 7, 3), dtype=np.float32)
    over = rgb.copy()
    over[0, 0] = [1.00005, -0.00005, 0.5]  # within the tolerance: clipped first
    for img in (rgb, over, rgb[..., 0], rgb[..., :1], rgb.astype(np.float64)):
        got = check_gray(img)
        np.testing.assert_array_equal(got, as_gray(check_image(img)))
        assert got.dtype == np.float32 and got.ndim == 2
        assert not np.shares_memory(got, img)  # callers may change it in place
    for bad, err in ((np.full((4, 4, 3), np.nan, np.float32), ValueError),
                     (np.full((4, 4, 3), np.inf, np.float32), ValueError),
                     (np.full((4, 4, 3), 1.5, np.float32), ValueError),
                     (np.zeros((4, 4, 3), np.uint8), TypeError)):
        with pytest.raises(err):
            check_gray(bad)
