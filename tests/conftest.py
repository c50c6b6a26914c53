import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture
def square():
    """A dark square on white paper, float32 gray (64, 64)."""
    img = np.ones((64, 64), np.float32)
    img[16:48, 16:48] = 0.15
    return img


@pytest.fixture
def photo(rng):
    """A small RGB test photo: smooth gradient, two shapes and mild noise, float32 [0, 1]."""
    h, w = 96, 128
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    img = np.stack([0.6 + 0.3 * x / w, 0.5 + 0.2 * y / h, 0.7 * np.ones((h, w))], -1)
    img[20:60, 20:60] *= 0.3
    rr = (x - 90) ** 2 + (y - 50) ** 2 < 18**2
    img[rr] = [0.9, 0.2, 0.1]
    img = img + 0.02 * rng.standard_normal(img.shape)
    return np.clip(img, 0, 1).astype(np.float32)


def _devices():
    out = ["cpu"]
    try:
        import torch

        if torch.cuda.is_available():
            out.append("cuda")
    except ImportError:
        pass
    return out


@pytest.fixture(params=_devices())
def device(request):
    return request.param


@pytest.fixture
def one_torch_thread():
    """One torch thread for the test (restored after): depthwise backward passes slow down badly
    when the threads share a busy core; no result depends on it."""
    torch = pytest.importorskip("torch")
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
