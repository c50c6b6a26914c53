"""Classical pencil drawing (Lu, Xu & Jia 2012) with a procedural pencil texture."""

from __future__ import annotations

import cv2
import numpy as np

from sketchcore.checks import (KERNEL_MAX, check_bool, check_gray, check_image, check_int, check_range,
                      check_seed, check_sigma, check_weights)

__all__ = ["pencil", "pencil_texture", "pencil_tone_histogram", "line_kernels", "graphite"]


def _rng(rng):
    rng = check_seed(rng, "rng", allow_none=True)
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def _check_weights(weights, name: str = "weights") -> np.ndarray:
    return check_weights(weights, name)


def line_kernels(size: int, directions: int = 8, width: float = 1.0) -> list[np.ndarray]:
    """Anti-aliased line-segment kernels through the centre, one per direction, each sums to 1.

    ``size``: integer in [3, 1537] (made odd), ``directions``: integer in [1, 360],
    ``width``: line width in pixels, in (0, 64].
    """
    size = check_int(size, "size", 3, KERNEL_MAX)
    directions = check_int(directions, "directions", 1, 360)
    width = check_range(width, "width", 0.0, 64.0, lo_open=True)
    size += 1 - size % 2
    c = (size - 1) / 2.0
    out = []
    for i in range(directions):
        th = np.pi * i / directions
        k = np.zeros((size, size), np.float32)
        dx, dy = np.cos(th) * c, np.sin(th) * c
        sh = 4  # sub-pixel precision bits of cv2.line
        p0 = (int(round((c - dx) * 2**sh)), int(round((c - dy) * 2**sh)))
        p1 = (int(round((c + dx) * 2**sh)), int(round((c + dy) * 2**sh)))
        cv2.line(k, p0, p1, 1.0, thickness=max(1, int(round(width))), lineType=cv2.LINE_AA, shift=sh)
        out.append(k / k.sum())
    return out


def pencil_tone_histogram(
    *, weights=(52.0, 37.0, 11.0), sigma_b: float = 9.0, u_a: float = 105.0, u_b: float = 225.0,
    mu_d: float = 90.0, sigma_d: float = 11.0,
) -> np.ndarray:
    """The parametric pencil tone distribution of Lu et al. (2012), eq. 4-6, on 256 levels.

    A mixture of a Laplacian peak at white (bright layer, ``sigma_b``), a uniform mid-tone
    band ``[u_a, u_b]`` and a Gaussian dark layer (``mu_d``, ``sigma_d``), with mixture
    ``weights`` (bright, mid, dark); all parameters in 0..255 grey levels as in the paper.

    Ranges: ``weights`` three finite numbers in [0, 1e6] with a positive sum; ``sigma_b`` and
    ``sigma_d`` in (0, 255]; ``u_a < u_b`` and ``mu_d`` in [0, 255].

    Returns:
        float64 (256,) probabilities summing to 1.
    """
    w = _check_weights(weights)
    sigma_b = check_range(sigma_b, "sigma_b", 0.0, 255.0, lo_open=True)
    sigma_d = check_range(sigma_d, "sigma_d", 0.0, 255.0, lo_open=True)
    u_a = check_range(u_a, "u_a", 0.0, 255.0)
    u_b = check_range(u_b, "u_b", 0.0, 255.0)
    mu_d = check_range(mu_d, "mu_d", 0.0, 255.0)
    if not u_a < u_b:
        raise ValueError(f"u_a must be < u_b, got u_a={u_a!r}, u_b={u_b!r}")
    v = np.arange(256, dtype=np.float64)
    p1 = np.exp(-(255.0 - v) / sigma_b) / sigma_b
    p2 = np.where((v >= u_a) & (v <= u_b), 1.0 / (u_b - u_a), 0.0)
    p3 = np.exp(-((v - mu_d) ** 2) / (2 * sigma_d**2)) / np.sqrt(2 * np.pi * sigma_d**2)
    p = w[0] * p1 / p1.sum() + w[1] * p2 / p2.sum() + w[2] * p3 / p3.sum()
    return p / p.sum()


def pencil_texture(shape, *, rng=None, angle: float = 50.0, length: int | None = None,
                   darkness: float = 0.55) -> np.ndarray:
    """Procedural graphite texture: two layers of directional streaks over paper grain.

    Uniform noise is smeared along ``angle`` (and a second layer 20 degrees off it) with
    line kernels of ``length`` pixels, so it looks like hatching with a soft pencil on
    grained paper; nothing is loaded from disk.

    Args:
        shape: (H, W) of the texture, each an integer in [1, 65536].
        rng: ``numpy.random.Generator``, int seed in [0, 2**63 - 1] or None (fresh entropy).
        angle: main hatching direction, degrees in [-360, 360] (0 = horizontal,
            counter-clockwise).
        length: streak length in pixels, integer in [3, 1537] (default: 1/12 of the shorter
            side, 9..61).
        darkness: mean ink of the texture in [0.05, 0.95].

    Returns:
        float32 (H, W) paper-white texture with values in [0.05, 0.98] (1 = white).
    """
    if not isinstance(shape, (tuple, list)) or len(shape) != 2:
        raise ValueError(f"shape must be a pair (H, W), got {shape!r}")
    h, w = check_int(shape[0], "shape[0]", 1, 65536), check_int(shape[1], "shape[1]", 1, 65536)
    angle = check_range(angle, "angle", -360.0, 360.0)
    darkness = check_range(darkness, "darkness", 0.05, 0.95)
    if length is None:
        length = int(np.clip(min(h, w) // 12, 9, 61))
    length = check_int(length, "length", 3, KERNEL_MAX)
    g = _rng(rng)
    acc = np.zeros((h, w), np.float32)
    for k, (da, wt) in enumerate(((0.0, 0.65), (20.0, 0.35))):
        noise = (g.random((h, w), dtype=np.float32) < 0.12).astype(np.float32)
        size = length + 1 - length % 2
        c = (size - 1) / 2.0
        th = np.deg2rad(angle + da)
        ker = np.zeros((size, size), np.float32)
        cv2.line(ker, (int(c - np.cos(th) * c), int(c + np.sin(th) * c)),
                 (int(c + np.cos(th) * c), int(c - np.sin(th) * c)), 1.0, 1, cv2.LINE_AA)
        ker /= ker.sum()
        acc += wt * cv2.filter2D(noise, -1, ker, borderType=cv2.BORDER_REFLECT)
    grain = cv2.GaussianBlur(g.standard_normal((h, w), dtype=np.float32), (0, 0), 0.7)
    acc = (acc - acc.mean()) / (acc.std() + 1e-6) + 0.25 * grain
    ink = darkness + 0.18 * acc
    return np.clip(1.0 - ink, 0.05, 0.98).astype(np.float32)


def _match_histogram(img: np.ndarray, target_p: np.ndarray) -> np.ndarray:
    """Map img (values in [0, 1]) so that its histogram follows target_p (256 bins)."""
    q = np.clip((img * 255.0 + 0.5).astype(np.int32), 0, 255)
    hist = np.bincount(q.ravel(), minlength=256).astype(np.float64)
    cdf = np.cumsum(hist) / hist.sum()
    tcdf = np.cumsum(target_p)
    lut = np.interp(cdf, tcdf, np.arange(256)) / 255.0
    return lut[q].astype(np.float32)


def _dot(u: np.ndarray, v: np.ndarray) -> float:
    # NumPy's pairwise sum, not BLAS ddot: OpenBLAS splits long dot products over threads, so
    # their last bits (and then the texture) would depend on the thread count
    return float(np.add.reduce(u * v))


def _pcg(a, b: np.ndarray, x0: np.ndarray, minv: np.ndarray, *, rtol: float, maxiter: int) -> np.ndarray:
    """Jacobi-preconditioned conjugate gradients, the iteration of scipy.sparse.linalg.cg
    (stop at ||r|| < rtol ||b||), with reproducible dot products (:func:`_dot`)."""
    bnrm = np.sqrt(_dot(b, b))
    if bnrm == 0:
        return np.zeros_like(b)
    atol = rtol * bnrm
    x = x0.astype(np.float64, copy=True)
    r = b - a @ x
    p, rho_prev = None, 1.0
    for _ in range(maxiter):
        if np.sqrt(_dot(r, r)) < atol:
            break
        z = minv * r
        rho = _dot(r, z)
        p = z.copy() if p is None else z + (rho / rho_prev) * p
        q = a @ p
        pq = _dot(p, q)
        if pq == 0:
            break
        alpha = rho / pq
        x += alpha * p
        r -= alpha * q
        rho_prev = rho
    return x


def _solve_beta(ln_h: np.ndarray, ln_j: np.ndarray, lam: float) -> np.ndarray:
    """argmin_b ||b ln H - ln J||^2 + lam ||grad b||^2 (Lu et al. 2012, eq. 8), by CG."""
    import scipy.sparse as sp  # here: importing it costs a third of a second that other styles skip

    h, w = ln_h.shape
    n = h * w
    dx = sp.diags([-np.ones(w), np.ones(w - 1)], [0, 1], shape=(w, w)).tolil()
    dx[w - 1, w - 1] = 0
    dy = sp.diags([-np.ones(h), np.ones(h - 1)], [0, 1], shape=(h, h)).tolil()
    dy[h - 1, h - 1] = 0
    dxx = sp.kron(sp.eye(h), dx.tocsr())
    dyy = sp.kron(dy.tocsr(), sp.eye(w))
    lh = ln_h.ravel().astype(np.float64)
    a = sp.diags(lh * lh) + lam * (dxx.T @ dxx + dyy.T @ dyy)
    b = lh * ln_j.ravel()
    minv = 1.0 / (lh * lh + 4 * lam)
    x0 = (ln_j.ravel() / np.where(np.abs(lh) > 1e-6, lh, -1e-6)).clip(0, 20)
    beta = _pcg(a.tocsr(), b, x0, minv, rtol=1e-5, maxiter=300)
    return beta.reshape(h, w).astype(np.float32)


def _stroke_ink(img, kernel_fraction, directions, line_width, stroke_gamma) -> np.ndarray:
    """Step 1, the stroke map: the gradient classified by its strongest line-segment direction,
    each class convolved with its segment again and summed; ink in [0, 1]."""
    h, w = img.shape
    gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=1)
    gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=1)
    # np.sqrt, not cv2.magnitude: OpenCV's IPP magnitude rounds differently depending on the
    # alignment of its buffers, which changes from call to call (the first call in a process
    # differed from later ones by a few grey levels)
    grad = np.sqrt(gx * gx + gy * gy)
    ks = min(KERNEL_MAX, max(3, int(round(max(h, w) * kernel_fraction))))
    kernels = line_kernels(ks, directions, line_width)
    resp = np.stack([cv2.filter2D(grad, -1, k, borderType=cv2.BORDER_REFLECT) for k in kernels])
    best = np.argmax(resp, axis=0)
    stroke = np.zeros_like(img)
    for i, k in enumerate(kernels):
        ci = np.where(best == i, grad, 0.0).astype(np.float32)
        stroke += cv2.filter2D(ci, -1, k, borderType=cv2.BORDER_REFLECT)
    m = float(np.quantile(stroke, 0.995)) if stroke.size > 1 else float(stroke.max())
    return np.clip(stroke / m, 0.0, 1.0) ** stroke_gamma if m > 0 else np.zeros_like(img)


def _pencil_tone(img, tone_blur, weights) -> np.ndarray:
    """Step 2, the tone map: the (blurred) luminance histogram-matched to the pencil tones."""
    lum = cv2.GaussianBlur(img, (0, 0), tone_blur) if tone_blur > 0 else img
    tone = _match_histogram(lum, pencil_tone_histogram(weights=weights))
    return np.clip(tone, 1e-3, 1.0)


def _textured_tone(tone, rng, angle, lam) -> np.ndarray:
    """Step 3, the texture rendering ``P ** beta`` of the tone (paper white = 1); ``beta`` is
    smooth, so it is solved at <= 256 px and upsampled."""
    h, w = tone.shape
    tex = pencil_texture((h, w), rng=rng, angle=angle)
    scale = min(1.0, 256.0 / max(h, w))
    sh, sw = max(2, int(round(h * scale))), max(2, int(round(w * scale)))
    small_tex = cv2.resize(tex, (sw, sh), interpolation=cv2.INTER_AREA)
    small_tone = cv2.resize(tone, (sw, sh), interpolation=cv2.INTER_AREA)
    beta = _solve_beta(np.log(small_tex), np.log(small_tone), lam * scale * scale)
    beta = cv2.resize(beta, (w, h), interpolation=cv2.INTER_CUBIC).clip(0.0, None)
    return np.power(tex, beta)


def graphite(tone: np.ndarray, *, rng=0, angle: float = 50.0, texture_lambda: float = 0.2) -> np.ndarray:
    """Any tone drawn as graphite: the texture rendering of Lu, Xu & Jia (2012), step 3.

    The procedural pencil texture ``P`` (:func:`pencil_texture`) is raised to a smooth power
    ``beta`` fitted so that ``P ** beta`` has the tone's darkness locally (eq. 8): strokes of
    graphite where the tone is dark, bare paper grain where it is light. ``tone`` is ink (1 =
    full graphite), e.g. a learned tone head's map.

    Args:
        tone: float32 (H, W) ink in [0, 1].
        rng: integer seed or ``numpy.random.Generator`` for the texture.
        angle: the direction of the strokes, degrees in [-360, 360].
        texture_lambda: smoothness weight ``lambda`` of ``beta``, in (0, 100].

    Returns:
        float32 (H, W) ink in [0, 1].

    Example:
        >>> import numpy as np
        >>> t = np.tile(np.linspace(0, 0.9, 64, dtype=np.float32), (48, 1))
        >>> g = graphite(t)
        >>> g.shape, bool(g[:, :8].mean() < g[:, -8:].mean())
        ((48, 64), True)
    """
    t = check_image(tone, name="tone", channels=(1,))
    angle = check_range(angle, "angle", -360.0, 360.0)
    texture_lambda = check_range(texture_lambda, "texture_lambda", 0.0, 100.0, lo_open=True)
    paper = np.clip(1.0 - t, 1e-3, 1.0).astype(np.float32)
    return np.clip(1.0 - _textured_tone(paper, _rng(rng), angle, texture_lambda), 0, 1).astype(np.float32)


def pencil(
    image: np.ndarray,
    *,
    kernel_fraction: float = 1 / 30,
    line_width: float = 1.0,
    stroke_gamma: float = 1.0,
    directions: int = 8,
    weights=(52.0, 37.0, 11.0),
    texture_lambda: float = 0.2,
    texture_angle: float = 50.0,
    tone_blur: float = 1.0,
    rng=0,
    return_parts: bool = False,
):
    """Pencil drawing of Lu, Xu & Jia (2012): stroke map times textured pencil tone.

    1. *Stroke*: the gradient magnitude ``G`` is classified by the direction of the line
       segment (one of ``directions``, length ``kernel_fraction`` of the image size) whose
       convolution with ``G`` responds most; convolving each class with its segment again and
       summing gives the stroke map (lines that extend slightly past their ends, like pencil).
    2. *Tone*: the luminance is histogram-matched to the parametric pencil tone
       distribution (:func:`pencil_tone_histogram`).
    3. *Texture*: the procedural pencil texture ``P`` (:func:`pencil_texture`) is raised to
       the power ``beta`` that solves ``min ||beta ln P - ln J||^2 + lambda ||grad beta||^2``,
       so repeated strokes of the same pencil reproduce the tone ``J``.

    The rendering is ``R = S * P**beta``; the returned ink map is ``1 - R``.

    Reference: C. Lu, L. Xu, J. Jia, "Combining Sketch and Tone for Pencil Drawing
    Production", NPAR 2012. doi:10.2312/PE/NPAR/NPAR12/065-073

    The output is bit-identical for the same input and ``rng`` seed, across calls and
    processes (no OpenCV/IPP routine whose rounding depends on buffer alignment, no BLAS
    reduction whose rounding depends on the thread count).

    Args:
        image: float32 (H, W) or (H, W, 3) RGB in [0, 1].
        kernel_fraction: line segment length as a fraction of the larger image side, in
            [0.001, 0.5] (the segment is at least 3 and at most 1537 px long).
        line_width: width of the segments, pixels, in (0, 16].
        stroke_gamma: exponent on the stroke ink, in (0, 10] (> 1 gives lighter, sparser
            strokes).
        directions: number of stroke directions, integer in [2, 64].
        weights: (bright, mid-tone, dark) weights of the tone distribution: three finite
            numbers in [0, 1e6] with a positive sum.
        texture_lambda: smoothness weight ``lambda`` of the texture exponent, in (0, 100].
        texture_angle: hatching direction of the texture, degrees in [-360, 360].
        tone_blur: Gaussian blur of the luminance before tone mapping, pixels, in [0, 64].
        rng: integer seed in [0, 2**63 - 1] or ``numpy.random.Generator`` for the texture.
        return_parts: also return ``(stroke_ink, tone_ink)`` (a bool).

    Returns:
        float32 (H, W) ink map in [0, 1]; with ``return_parts`` a tuple
        ``(ink, stroke_ink, tone_ink)``.

    Example:
        >>> import numpy as np
        >>> from filters import pencil
        >>> img = np.ones((64, 64), np.float32); img[16:48, 16:48] = 0.3
        >>> ink = pencil(img)
        >>> ink.shape, bool(ink[32, 32] > ink[4, 4])
        ((64, 64), True)
    """
    kernel_fraction = check_range(kernel_fraction, "kernel_fraction", 1e-3, 0.5)
    line_width = check_range(line_width, "line_width", 0.0, 16.0, lo_open=True)
    stroke_gamma = check_range(stroke_gamma, "stroke_gamma", 0.0, 10.0, lo_open=True)
    directions = check_int(directions, "directions", 2, 64)
    _check_weights(weights)
    texture_lambda = check_range(texture_lambda, "texture_lambda", 0.0, 100.0, lo_open=True)
    texture_angle = check_range(texture_angle, "texture_angle", -360.0, 360.0)
    tone_blur = check_sigma(tone_blur, "tone_blur", allow_zero=True)
    rng = check_seed(rng, "rng", allow_none=True)
    return_parts = check_bool(return_parts, "return_parts")
    img = check_gray(image)
    stroke_ink = _stroke_ink(img, kernel_fraction, directions, line_width, stroke_gamma)
    tone = _pencil_tone(img, tone_blur, weights)
    textured = _textured_tone(tone, rng, texture_angle, texture_lambda)
    rendered = (1.0 - stroke_ink) * textured
    ink = np.clip(1.0 - rendered, 0.0, 1.0).astype(np.float32)
    if return_parts:
        return ink, stroke_ink.astype(np.float32), (1.0 - textured).astype(np.float32)
    return ink
