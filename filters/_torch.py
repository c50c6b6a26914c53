"""Differentiable torch versions of XDoG and Sobel (kornia), as a function plus a module."""

from __future__ import annotations

try:
    import kornia
    import torch
    from torch import nn
except ImportError as exc:  # pragma: no cover - exercised only without torch
    raise ImportError(
        "filters.xdog_torch / filters.sobel_torch need torch and kornia: "
        "pip install 'sketchify[torch]'"
    ) from exc

__all__ = ["xdog_torch", "XDoG", "sobel_torch", "Sobel", "rgb_to_luma"]


def _check_bchw(x: torch.Tensor, name: str = "image") -> None:
    if not isinstance(x, torch.Tensor):
        raise TypeError(f"{name} must be a torch.Tensor, got {type(x).__name__}")
    if x.ndim != 4 or x.shape[1] not in (1, 3):
        raise ValueError(f"{name} must have shape (B, 1|3, H, W), got {tuple(x.shape)}")
    if not x.is_floating_point():
        raise TypeError(f"{name} must be a floating point tensor, got {x.dtype}")


def rgb_to_luma(x: torch.Tensor) -> torch.Tensor:
    """(B, 3, H, W) RGB -> (B, 1, H, W) Rec. 601 luma; (B, 1, H, W) is returned unchanged."""
    if x.shape[1] == 1:
        return x
    w = torch.tensor([0.299, 0.587, 0.114], dtype=x.dtype, device=x.device).view(1, 3, 1, 1)
    return (x * w).sum(1, keepdim=True)


def _blur(x: torch.Tensor, sigma: float) -> torch.Tensor:
    r = max(1, int(torch.tensor(3.0 * sigma).ceil().item()))
    return kornia.filters.gaussian_blur2d(x, (2 * r + 1, 2 * r + 1), (sigma, sigma),
                                          border_type="reflect")


def xdog_torch(
    image: torch.Tensor,
    *,
    sigma: float = 0.8,
    k: float = 1.6,
    p: float = 20.0,
    epsilon: float = 0.7,
    phi: float = 10.0,
) -> torch.Tensor:
    """Differentiable XDoG (soft thresholding) of Winnemöller et al. (2012).

    Same definition as :func:`filters.xdog` with ``threshold="soft"``; the step at
    ``epsilon`` is continuous, so the output is differentiable almost everywhere.

    Args:
        image: (B, 1 or 3, H, W) float tensor in [0, 1], RGB or gray.
        sigma, k, p, epsilon, phi: as :func:`filters.xdog`, with the same ranges.

    Returns:
        (B, 1, H, W) ink map in [0, 1], on the input's device and dtype.

    Reference: doi:10.1016/j.cag.2012.03.004

    Example:
        >>> import torch
        >>> from filters import xdog_torch
        >>> xdog_torch(torch.rand(2, 3, 16, 16)).shape
        torch.Size([2, 1, 16, 16])
    """
    from sketchcore.checks import check_range
    from ._xdog import _check_dog

    _check_bchw(image)
    sigma, k, p = _check_dog(sigma, k, p)  # same ranges as filters.xdog
    phi = check_range(phi, "phi", 0.0, 1e4, lo_open=True)
    epsilon = check_range(epsilon, "epsilon", -1e3, 1e3)
    lum = rgb_to_luma(image)
    s = (1 + p) * _blur(lum, sigma) - p * _blur(lum, sigma * k)
    paper = torch.where(s >= epsilon, torch.ones_like(s), 1 + torch.tanh(phi * (s - epsilon)))
    return (1 - paper).clamp(0, 1)


class XDoG(nn.Module):
    """Module form of :func:`xdog_torch`; stores the hyperparameters."""

    def __init__(self, sigma: float = 0.8, k: float = 1.6, p: float = 20.0,
                 epsilon: float = 0.7, phi: float = 10.0) -> None:
        super().__init__()
        self.sigma, self.k, self.p, self.epsilon, self.phi = sigma, k, p, epsilon, phi

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return xdog_torch(image, sigma=self.sigma, k=self.k, p=self.p, epsilon=self.epsilon,
                          phi=self.phi)

    def extra_repr(self) -> str:
        return f"sigma={self.sigma}, k={self.k}, p={self.p}, epsilon={self.epsilon}, phi={self.phi}"


def sobel_torch(image: torch.Tensor, *, eps: float = 1e-6, normalized: bool = True) -> torch.Tensor:
    """Differentiable Sobel gradient magnitude of the luminance (kornia ``spatial_gradient``).

    Args:
        image: (B, 1 or 3, H, W) float tensor in [0, 1].
        eps: added under the square root so the gradient exists where the image is flat,
            in [0, 1].
        normalized: use kornia's normalized kernels (divided by 8, matching
            :func:`filters.sobel` with ``normalize="none"``).

    Returns:
        (B, 1, H, W) gradient magnitude (luminance units per pixel).

    Example:
        >>> import torch
        >>> from filters import sobel_torch
        >>> sobel_torch(torch.rand(1, 1, 8, 8)).shape
        torch.Size([1, 1, 8, 8])
    """
    from sketchcore.checks import check_bool, check_range

    _check_bchw(image)
    eps = check_range(eps, "eps", 0.0, 1.0)
    normalized = check_bool(normalized, "normalized")
    g = kornia.filters.spatial_gradient(rgb_to_luma(image), mode="sobel", order=1,
                                        normalized=normalized)
    return torch.sqrt(g[:, :, 0] ** 2 + g[:, :, 1] ** 2 + eps)


class Sobel(nn.Module):
    """Module form of :func:`sobel_torch`."""

    def __init__(self, eps: float = 1e-6, normalized: bool = True) -> None:
        super().__init__()
        self.eps, self.normalized = eps, normalized

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return sobel_torch(image, eps=self.eps, normalized=self.normalized)
