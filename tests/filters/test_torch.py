import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("kornia")

import filters  # noqa: E402


def test_xdog_torch_matches_numpy(square):
    x = torch.from_numpy(square)[None, None]
    t = filters.xdog_torch(x, sigma=1.0, p=20, epsilon=0.5, phi=10)[0, 0].numpy()
    n = filters.xdog(square, sigma=1.0, p=20, epsilon=0.5, phi=10)
    assert np.abs(t - n).mean() < 0.01


def test_module_equals_function(photo):
    x = torch.from_numpy(photo).permute(2, 0, 1)[None]
    m = filters.XDoG(sigma=1.2, p=10)
    assert torch.allclose(m(x), filters.xdog_torch(x, sigma=1.2, p=10))
    s = filters.Sobel()
    assert torch.allclose(s(x), filters.sobel_torch(x))
    assert "sigma=1.2" in repr(m)


def test_sobel_torch_matches_numpy(square):
    x = torch.from_numpy(square)[None, None]
    t = filters.sobel_torch(x, eps=0)[0, 0].numpy()
    n, _ = filters.sobel(square, normalize="none")
    np.testing.assert_allclose(t[2:-2, 2:-2], n[2:-2, 2:-2], atol=1e-5)


def test_shapes_and_device(device):
    x = torch.rand(2, 3, 20, 24, device=device)
    assert filters.xdog_torch(x).shape == (2, 1, 20, 24)
    assert filters.sobel_torch(x).device.type == device


def test_gradcheck_xdog():
    g = torch.Generator().manual_seed(0)
    x = torch.rand(1, 1, 8, 8, dtype=torch.float64, generator=g, requires_grad=True)
    # epsilon above the image range keeps every pixel on the smooth tanh branch
    assert torch.autograd.gradcheck(lambda t: filters.xdog_torch(t, sigma=0.8, epsilon=1.5, phi=2.0),
                                    (x,), eps=1e-6, atol=1e-5)


def test_gradcheck_sobel():
    g = torch.Generator().manual_seed(0)
    x = torch.rand(1, 3, 7, 7, dtype=torch.float64, generator=g, requires_grad=True)
    assert torch.autograd.gradcheck(filters.sobel_torch, (x,), eps=1e-6, atol=1e-5)


def test_bad_input():
    with pytest.raises(ValueError):
        filters.xdog_torch(torch.rand(3, 8, 8))
    with pytest.raises(TypeError):
        filters.sobel_torch(np.zeros((1, 1, 4, 4)))
    with pytest.raises(ValueError):
        filters.xdog_torch(torch.rand(1, 1, 8, 8), sigma=0)
