"""Edge tangent flow and the flow-based difference of Gaussians (Coherent Line Drawing)."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import check_gray, check_in, check_int, check_range, check_sigma
from ._gauss import gaussian

__all__ = ["edge_tangent_flow", "structure_tensor_flow", "fdog"]


def _check_etf(radius, iterations, eta, sigma, prefix=""):
    return (check_int(radius, prefix + "radius", 1, 64),
            check_int(iterations, prefix + "iterations", 0, 50),
            check_range(eta, prefix + "eta", 0.0, 100.0, lo_open=True),
            check_sigma(sigma, prefix + "sigma", allow_zero=True))


def edge_tangent_flow(
    image: np.ndarray,
    *,
    radius: int = 5,
    iterations: int = 3,
    eta: float = 1.0,
    sigma: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Edge tangent flow (ETF) of Kang, Lee & Chui (2007), computed iteratively.

    The initial tangent is the Sobel gradient rotated by 90 degrees; each iteration replaces
    every tangent by the weighted sum over a (2 radius + 1) neighbourhood of
    ``phi(x, y) t(y) w_m(x, y) w_d(x, y)`` with the magnitude weight
    ``w_m = (1 + tanh(eta (g(y) - g(x)))) / 2``, the direction weight
    ``w_d = |t(x) . t(y)|`` and the sign ``phi = sign(t(x) . t(y))``, then normalizes.
    As in the authors' implementation the square kernel is applied separably, a horizontal
    pass followed by a vertical one, which keeps the cost linear in the radius. From
    :data:`JIT_PIXELS` pixels (or once numba is loaded) the passes run as compiled kernels
    (:mod:`filters._etf_jit`) that add the same terms in the same order.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        radius: kernel radius, pixels, integer in [1, 64].
        iterations: number of smoothing iterations, integer in [0, 50] (2-3 is typical).
        eta: falloff of the magnitude weight, in (0, 100].
        sigma: Gaussian pre-smoothing before the gradient, pixels, in [0, 64] (0 = none).

    Returns:
        (tangent, magnitude): float32 (H, W, 2) unit tangents (tx, ty) in image
        coordinates (x right, y down; zero where the image is flat) and the normalized
        gradient magnitude (H, W) in [0, 1].

    Reference: H. Kang, S. Lee, C. K. Chui, "Coherent Line Drawing", NPAR 2007.
    doi:10.1145/1274871.1274878
    """
    radius, iterations, eta, sigma = _check_etf(radius, iterations, eta, sigma)
    eta = np.float32(eta)
    img = check_gray(image)
    sm = gaussian(img, sigma)
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8)
    # not cv2.magnitude: its IPP path rounds differently depending on buffer alignment
    mag = np.sqrt(gx * gx + gy * gy)
    mmax = float(mag.max())
    g = (mag / mmax) if mmax > 0 else mag
    inv = np.where(mag > 1e-12, 1.0 / np.maximum(mag, 1e-12), 0.0).astype(np.float32)
    tx = (-gy * inv).astype(np.float32)
    ty = (gx * inv).astype(np.float32)
    jit = _etf_kernels(img.size)
    for _ in range(iterations):
        for axis in (1, 0):
            n = img.shape[axis]
            r = min(radius, n - 1)
            if jit is not None:  # the same sums, pixel by pixel (filters._etf_jit)
                ax, ay = (jit.etf_rows if axis == 1 else jit.etf_cols)(tx, ty, g.astype(np.float32), r,
                                                                       np.float32(2 * eta))
                tx, ty = _normalised(ax, ay)
                continue
            pad = [(0, 0), (0, 0)]
            pad[axis] = (r, r)
            ptx = np.pad(tx, pad, mode="edge")
            pty = np.pad(ty, pad, mode="edge")
            pg = np.pad(g, pad, mode="edge")
            ax = np.zeros_like(tx)
            ay = np.zeros_like(ty)
            import numexpr as ne  # here, not at import: the learned styles never need it

            for d in range(-r, r + 1):
                sl = [slice(None), slice(None)]
                sl[axis] = slice(r + d, r + d + n)
                sl = tuple(sl)
                yx, yy, yg = ptx[sl], pty[sl], pg[sl]
                # phi * w_d = sign(dot) * |dot| = dot; w_m = (1 + tanh(eta (g(y) - g(x)))) / 2
                # (1 + tanh(u)) / 2 == 1 / (1 + exp(-2u)), and exp is far cheaper than tanh
                wgt = ne.evaluate("(tx * yx + ty * yy) / (1 + exp(-2 * eta * (yg - g)))")
                ne.evaluate("ax + wgt * yx", out=ax)
                ne.evaluate("ay + wgt * yy", out=ay)
            tx, ty = _normalised(ax, ay)
    return np.stack([tx, ty], axis=-1), g.astype(np.float32)


def _normalised(ax, ay):
    norm = np.sqrt(ax * ax + ay * ay)
    ok = norm > 1e-12
    return (np.where(ok, ax / np.where(ok, norm, 1.0), 0.0).astype(np.float32),
            np.where(ok, ay / np.where(ok, norm, 1.0), 0.0).astype(np.float32))


def structure_tensor_flow(image: np.ndarray, *, sigma: float = 1.0,
                          tensor_sigma: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Edge tangents from the smoothed structure tensor (Kyprianidis & Döllner 2008).

    The tensor ``[gx², gx gy; gx gy, gy²]`` of the Sobel gradient is blurred with a Gaussian of
    ``tensor_sigma``; the tangent is its minor eigenvector, the direction of least change. It
    gives a smooth, coherent flow like :func:`edge_tangent_flow` (the tensor is averaged without
    the sign problem that the ETF's ``phi`` term solves) at the cost of five blurs: about a
    tenth of the ETF's time.

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma: Gaussian pre-smoothing before the gradient, pixels, in [0, 64] (0 = none).
        tensor_sigma: scale of the tensor's smoothing, pixels, in (0, 64]; larger = smoother,
            more coherent flow, less detail in its corners.

    Returns:
        (tangent, magnitude) as :func:`edge_tangent_flow`: float32 (H, W, 2) unit tangents
        (zero where the image is flat) and the normalized edge strength (the square root of
        the major eigenvalue) in [0, 1].

    Reference: J. E. Kyprianidis, J. Döllner, "Image Abstraction by Structure Adaptive
    Filtering", EG UK TPCG 2008.

    Example:
        >>> import numpy as np
        >>> from filters import structure_tensor_flow
        >>> img = np.zeros((32, 32), np.float32); img[:, 16:] = 1.0
        >>> t, g = structure_tensor_flow(img)
        >>> [round(float(v), 3) for v in np.abs(t[16, 16])]  # along the vertical edge
        [0.0, 1.0]
    """
    sigma = check_sigma(sigma, "sigma", allow_zero=True)
    tensor_sigma = check_sigma(tensor_sigma, "tensor_sigma")
    return _tensor_flow(gaussian(check_gray(image), sigma), tensor_sigma)


def _tensor_flow(sm: np.ndarray, tensor_sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`structure_tensor_flow` of the checked, smoothed luminance ``sm``."""
    gx = cv2.Sobel(sm, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8)
    gy = cv2.Sobel(sm, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8)
    e = gaussian(gx * gx, tensor_sigma, "tensor_sigma")
    f = gaussian(gx * gy, tensor_sigma, "tensor_sigma")
    g = gaussian(gy * gy, tensor_sigma, "tensor_sigma")
    theta = np.arctan2(2 * f, e - g)  # twice the angle of the gradient (major eigenvector)
    theta *= 0.5
    root = np.sqrt((e - g) ** 2 + 4 * f * f)
    major = 0.5 * (e + g + root)  # the major eigenvalue
    ok = (e + g) > 1e-12
    tangent = np.zeros(sm.shape + (2,), np.float32)
    tangent[..., 0] = np.where(ok, -np.sin(theta), 0.0)
    tangent[..., 1] = np.where(ok, np.cos(theta), 0.0)
    strength = np.sqrt(np.maximum(major, 0.0))
    smax = float(strength.max())
    return tangent, (strength / smax if smax > 0 else strength).astype(np.float32)


#: from this many pixels the flow's passes run as compiled kernels (:mod:`filters._etf_jit`)
#: even in a process that has not loaded numba yet. In a fresh process loading numba and the
#: cached kernels cost 1.3-2 s on a 2-core machine (2026-12-20: a whole ``sketchify`` ink run
#: of 1 MP took 4.7 s with them and 3.3 s without, of 4 MP 9.6 s and 9.0 s), more than they
#: save below about 8 MP; once numba is loaded (a server, a batch worker, an SVG run's pen
#: order) every size uses them
JIT_PIXELS = 8_000_000


def _etf_kernels(pixels: int):
    """:mod:`filters._etf_jit` where it pays and numba is installed, else None."""
    import sys

    if pixels < JIT_PIXELS and "numba" not in sys.modules:
        return None
    try:
        from . import _etf_jit
    except ImportError:  # numba missing or broken: the vectorised passes give the same result
        return None
    return _etf_jit


def _gauss1d(sigma: float, radius: int) -> np.ndarray:
    s = np.arange(-radius, radius + 1, dtype=np.float64)
    return np.exp(-0.5 * (s / sigma) ** 2) / (np.sqrt(2 * np.pi) * sigma)


def _check_fdog(sigma_c, rho, sigma_m, tau, phi, pre_sigma, iterations, threshold):
    """The checked parameters (in the order of the signature; ``threshold`` last)."""
    checked = (check_sigma(sigma_c, "sigma_c"), check_range(rho, "rho", 0.0, 1.0),
               check_sigma(sigma_m, "sigma_m", allow_zero=True), check_range(tau, "tau", 0.0, 1.0),
               check_range(phi, "phi", 0.0, 1e4, lo_open=True),
               check_sigma(pre_sigma, "pre_sigma", allow_zero=True), check_int(iterations, "iterations", 1, 10))
    check_in(threshold, "threshold", ("soft", "hard", "none"))
    return checked


def _check_flow(flow, shape) -> np.ndarray:
    """The tangent field of a precomputed ``(tangent, magnitude)`` flow, checked against ``shape``."""
    if not isinstance(flow, (tuple, list)) or len(flow) != 2:
        raise ValueError("flow must be a (tangent, magnitude) pair from edge_tangent_flow()")
    tangent = np.asarray(flow[0], dtype=np.float32)
    if tangent.shape != shape + (2,):
        raise ValueError(f"flow tangent must have shape {shape + (2,)}, got {tangent.shape}")
    if not np.all(np.isfinite(tangent)):
        raise ValueError("flow tangent contains NaN or infinite values")
    return tangent


def _across_flow(src, f, grid, tx, ty) -> np.ndarray:
    """The 1D DoG ``f`` (taps -rc..rc) across the flow: sampled along the normal (the gradient
    direction, the tangent rotated by -90 degrees) through each pixel."""
    xs, ys = grid
    nx, ny = ty, -tx
    rc = (len(f) - 1) // 2
    resp = np.zeros(src.shape, np.float32)
    for i, s in enumerate(range(-rc, rc + 1)):
        if s == 0:
            resp += np.float32(f[i]) * src
            continue
        resp += np.float32(f[i]) * cv2.remap(src, xs + s * nx, ys + s * ny, cv2.INTER_LINEAR,
                                             borderMode=cv2.BORDER_REPLICATE)
    return resp


def _along_flow(resp, gm, grid, tx, ty) -> np.ndarray:
    """Gaussian ``gm`` (taps -rm..rm) of ``resp`` along the flow curve through each pixel, traced
    both ways with unit steps and bilinear sampling of the tangent (kept pointing onward)."""
    xs, ys = grid
    rm = (len(gm) - 1) // 2
    acc = np.float32(gm[rm]) * resp
    for direction in (1.0, -1.0):
        px, py = xs.copy(), ys.copy()
        dx, dy = direction * tx, direction * ty
        for k in range(1, rm + 1):
            px += dx
            py += dy
            acc += np.float32(gm[rm + k]) * cv2.remap(resp, px, py, cv2.INTER_LINEAR,
                                                      borderMode=cv2.BORDER_REPLICATE)
            if k == rm:
                break
            ntx = cv2.remap(tx, px, py, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            nty = cv2.remap(ty, px, py, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            sgn = np.where(ntx * dx + nty * dy < 0, -1.0, 1.0).astype(np.float32)
            dx, dy = ntx * sgn, nty * sgn
    return acc


def _along_flow_atrous(resp, sigma_m, grid, tx, ty) -> np.ndarray:
    """Gaussian of scale ``sigma_m`` along the flow as a cascade of 3-tap binomial filters
    ``[1, 2, 1] / 4`` at doubling steps ``d = 1, 2, 4, ...`` along each pixel's own tangent (the
    last step sized so the variances ``d² / 2`` add up to ``sigma_m²``): two bilinear samples
    per level (6 for ``sigma_m = 3``) where the traced curve takes 50. The long steps follow the
    straight tangent, not the curve, which rounds sharp bends a little."""
    xs, ys = grid
    var, d, out = float(sigma_m) ** 2, 1.0, resp
    while var > 1e-6:
        step = d if d * d / 2 <= var else float(np.sqrt(2 * var))
        sx, sy = np.float32(step) * tx, np.float32(step) * ty
        fwd = cv2.remap(out, xs + sx, ys + sy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        back = cv2.remap(out, xs - sx, ys - sy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        fwd += back
        fwd *= np.float32(0.25)
        out = np.float32(0.5) * out
        out += fwd
        var -= step * step / 2
        d *= 2
    return out


def fdog(
    image: np.ndarray,
    *,
    sigma_c: float = 1.0,
    rho: float = 0.99,
    sigma_m: float = 3.0,
    tau: float = 0.5,
    phi: float = 20.0,
    pre_sigma: float = 0.0,
    etf_radius: int = 5,
    etf_iterations: int = 2,
    etf_sigma: float = 1.0,
    iterations: int = 1,
    threshold: str = "soft",
    flow=None,
    flow_field: str = "etf",
    tensor_sigma: float = 2.0,
    along: str = "trace",
) -> np.ndarray:
    """Flow-based difference-of-Gaussians line drawing of Kang, Lee & Chui (2007).

    A 1D DoG ``f(s) = G_{sigma_c}(s) - rho G_{1.6 sigma_c}(s)`` is taken across the edge
    tangent flow (along the gradient direction), and its response is accumulated with a
    Gaussian of scale ``sigma_m`` along the flow curve through each pixel (traced with unit
    steps and bilinear sampling). Pixels with ``H < 0`` and ``1 + tanh(phi H) < tau`` are
    ink. Optional ``iterations > 1`` re-applies the filter to the photo with the previous
    lines drawn in, which closes gaps (the paper's iterative FDoG).

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        sigma_c: scale of the cross-edge DoG, pixels, in (0, 64]; controls line thickness.
        rho: noise/detail control in [0, 1] (0.9-1.0 is typical); smaller keeps fewer weak
            edges.
        sigma_m: scale of the smoothing along the flow, pixels, in [0, 64]; controls line
            coherence.
        tau: threshold in [0, 1] of the hard output (and for iterations); larger = more ink.
        phi: gain of the tanh ramp of the soft output (luminance in [0, 1]), in (0, 10000].
        pre_sigma: Gaussian pre-smoothing of the luminance, pixels, in [0, 64] (0 = none);
            suppresses texture at the price of detail.
        etf_radius, etf_iterations, etf_sigma: parameters of :func:`edge_tangent_flow`
            (``radius``, ``iterations``, ``sigma``; same ranges).
        iterations: FDoG iterations, integer in [1, 10].
        threshold: ``"soft"`` for an anti-aliased ink map ``-tanh(phi H)`` where
            ``H < 0``, ``"hard"`` for the binary map of the paper, ``"none"`` for the raw,
            unbounded filter response ``H`` itself (negative = ink; an edge strength).
        flow: optional precomputed ``(tangent, magnitude)`` from :func:`edge_tangent_flow`
            or :func:`structure_tensor_flow`.
        flow_field: the flow computed when ``flow`` is not given: ``"etf"`` (the paper's
            edge tangent flow, ``etf_*`` parameters) or ``"tensor"`` (the smoothed structure
            tensor, :func:`structure_tensor_flow` with ``tensor_sigma``; a tenth of the time).
        tensor_sigma: smoothing of the structure tensor, pixels, in (0, 64] (``"tensor"`` only).
        along: the smoothing along the flow: ``"trace"`` (the paper's: the flow curve traced
            with unit steps both ways) or ``"atrous"`` (doubling steps along each pixel's
            tangent, 6 samples instead of 50 for ``sigma_m = 3``).

    Returns:
        float32 (H, W) ink map in [0, 1] (1 = full ink); the raw response for
        ``threshold="none"``.

    Reference: H. Kang, S. Lee, C. K. Chui, "Coherent Line Drawing", NPAR 2007.
    doi:10.1145/1274871.1274878

    Example:
        >>> import numpy as np
        >>> from filters import fdog
        >>> img = np.ones((48, 48), np.float32); img[12:36, 12:36] = 0.1
        >>> ink = fdog(img, threshold="hard")
        >>> bool(ink[12, 20]), bool(ink[24, 24])
        (True, False)
    """
    sigma_c, rho, sigma_m, tau, phi, pre_sigma, iterations = _check_fdog(
        sigma_c, rho, sigma_m, tau, phi, pre_sigma, iterations, threshold)
    etf_radius, etf_iterations, _, etf_sigma = _check_etf(etf_radius, etf_iterations, 1.0, etf_sigma,
                                                          prefix="etf_")
    check_in(flow_field, "flow_field", ("etf", "tensor"))
    check_in(along, "along", ("trace", "atrous"))
    tensor_sigma = check_sigma(tensor_sigma, "tensor_sigma")
    img = check_gray(image)
    tangent = _check_flow(flow, img.shape) if flow is not None else None
    img = gaussian(img, pre_sigma, "pre_sigma")
    if tangent is None and flow_field == "tensor":
        # on the luminance already checked and smoothed by pre_sigma (etf_sigma is the ETF's own)
        tangent, _ = _tensor_flow(img, tensor_sigma)
    elif tangent is None:
        tangent, _ = edge_tangent_flow(img, radius=etf_radius, iterations=etf_iterations,
                                       sigma=etf_sigma)
    return _fdog_passes(img, np.ascontiguousarray(tangent[..., 0]),
                        np.ascontiguousarray(tangent[..., 1]), sigma_c, rho, sigma_m, tau, phi,
                        iterations, threshold, along)


def _fdog_passes(img, tx, ty, sigma_c, rho, sigma_m, tau, phi, iterations, threshold, along):
    """:func:`fdog` on the smoothed luminance ``img`` with the tangent field ``(tx, ty)``."""
    h, w = img.shape
    grid = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    sigma_s = 1.6 * sigma_c
    rc = int(np.ceil(3.0 * sigma_s))
    f = _gauss1d(sigma_c, rc) - rho * _gauss1d(sigma_s, rc)
    rm = int(np.ceil(3.0 * sigma_m)) if sigma_m > 0 else 0
    gm = _gauss1d(sigma_m, rm) if rm > 0 else np.ones(1)
    gm = gm / gm.sum()

    src = img
    ink = None
    for _ in range(iterations):
        resp = _across_flow(src, f, grid, tx, ty)
        if along == "atrous":
            acc = _along_flow_atrous(resp, sigma_m, grid, tx, ty)
        else:
            acc = _along_flow(resp, gm, grid, tx, ty)
        if threshold == "none" and iterations == 1:
            return acc
        soft = np.where(acc < 0, -np.tanh(phi * acc), 0.0).astype(np.float32)
        hard = (soft > 1.0 - tau).astype(np.float32)
        ink = {"soft": soft, "hard": hard, "none": acc}[threshold]
        src = np.minimum(img, 1.0 - hard)
    if threshold == "none":
        return ink.astype(np.float32)
    return np.clip(ink, 0.0, 1.0).astype(np.float32)
