"""Economical painterly strokes by direct optimisation (after Im2Painting).

A painting is T quadratic-Bézier strokes, each with 13 parameters in [0, 1]: start, middle and
end points (x, y as fractions of the canvas width / height), radius at start and end
(fractions of the canvas' longer side), transparency at start and end, and RGB. They are laid
over a white canvas in order through the soft rasterizer's paint mode, so a painting renders
at any size from its parameters.

Loss: ``lam_perc * L_perc(I, C_T) + lam_guide * mean_t L1(I, C_t)``: the guidance L1 on every
intermediate canvas (``smooth``), every k-th (``medium``, k = T / 50, i.e. 6 for 300 strokes) or
only the last (``coarse``); optional shape penalties ``max(0, S - T_s)`` summed over strokes:
control-polygon length with T_s = 0.3 (``short``), centre radius with T_s = 0.05 (``thin``), or
both (``short-thin``); ``noisy`` adds Gaussian noise (beta = 0.05) to the control points while
optimising (not when rendering). ``L_perc`` is any callable (the backends live in ``gan``);
without one, only the L1 terms are used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from ._raster import paint_guidance, rasterize
from ._strokes import StrokeSet

__all__ = ["PAINT_STYLES", "PaintParams", "paint_optimize", "params_to_strokes", "grid_init", "guidance_every",
           "render_painting", "painting_svg", "check_render_size", "MAX_RENDER_SIDE", "MAX_RENDER_PIXELS"]

#: longest side of a rendered painting, pixels
MAX_RENDER_SIDE = 16384
#: most pixels of one rendered painting (width x height): 2**24, 16.8 Mpx (4096 x 4096; 0.2 GB
#: as float32 RGB, about half a minute on one CPU core)
MAX_RENDER_PIXELS = 2**24
#: most pixels of all the frames of a painting-process animation together (2**25)
MAX_FRAME_PIXELS = 2**25
#: most steps of a run
MAX_STEPS = 100_000


def _int(value, name, lo, hi):
    from sketchcore.checks import check_int

    return check_int(value, name, lo, hi)


def check_render_size(width=None, height=None, *, aspect: float | None = None) -> tuple:
    """Check a requested render size before any work: ``width``/``height`` None or integers
    in [1, MAX_RENDER_SIDE] (16384), and (with the other side from ``aspect`` = height / width
    where only one is given) at most MAX_RENDER_PIXELS (2**24) pixels in all. Returns
    ``(width, height)`` as given; a ValueError names the parameter, range and value."""
    if width is not None:
        width = _int(width, "width", 1, MAX_RENDER_SIDE)
    if height is not None:
        height = _int(height, "height", 1, MAX_RENDER_SIDE)
    w, h = width, height
    if aspect is not None and (w is None) != (h is None):
        if w is None:
            w = max(1, round(h / aspect))
        else:
            h = max(1, round(w * aspect))
        if max(w, h) > MAX_RENDER_SIDE:
            name, v = ("width", width) if width is not None else ("height", height)
            raise ValueError(f"{name} = {v} makes a {w} x {h} px painting; its longer side must be "
                             f"at most {MAX_RENDER_SIDE} px")
    if w is not None and h is not None and w * h > MAX_RENDER_PIXELS:
        name, v = ("width", width) if width is not None else ("height", height)
        raise ValueError(f"{name} = {v} makes a {w} x {h} px painting ({w * h} px); at most "
                         f"{MAX_RENDER_PIXELS} px (e.g. 4096 x 4096) are allowed")
    return width, height


def _canvas_size(strokes, width=None, height=None) -> tuple[int, int]:
    w0, h0 = strokes.meta.get("width", width), strokes.meta.get("height", height)
    try:
        w0, h0 = int(w0), int(h0)
    except (TypeError, ValueError):
        raise ValueError(f"strokes.meta must hold the painting's integer width and height, got "
                         f"{w0!r} x {h0!r}") from None
    if not (1 <= w0 <= MAX_RENDER_SIDE and 1 <= h0 <= MAX_RENDER_SIDE):
        raise ValueError(f"strokes.meta width/height must be in [1, {MAX_RENDER_SIDE}], got {w0} x {h0}")
    return w0, h0

#: style -> (guidance every k-th canvas as a fraction of T (None = last only), shape penalties, noise)
PAINT_STYLES = {
    "smooth": (1 / 300, (), 0.0),
    "medium": (1 / 50, (), 0.0),
    "coarse": (None, (), 0.0),
    "short": (1 / 50, ("length",), 0.0),
    "thin": (1 / 50, ("radius",), 0.0),
    "short-thin": (1 / 50, ("length", "radius"), 0.0),
    "noisy": (1 / 50, (), 0.05),
}


@dataclass(frozen=True)
class PaintParams:
    """Direct optimisation settings (defaults follow the paper where it says, see module doc).

    ``size`` is the longer side of the optimisation canvas (the paper: 128); ``steps`` Adam
    steps at ``lr`` on the stroke parameters' logits; ``length_limit``/``radius_limit`` are
    T_s of the shape penalties, ``noise`` the control-point noise of ``noisy`` (beta).

    Stroke relocation (our addition, not in the paper; ``relocate_every=0`` turns it off):
    every ``relocate_every`` steps during the first 80% of the run, strokes whose visible area
    on the final canvas is below ``relocate_min`` of the canvas (hidden by later strokes, or
    shrunk to nothing) are re-seeded where the painting's error is largest, as small strokes
    with the photo's colour there, and moved to the end of the stroke order.

    Ranges (checked on construction, a ValueError names the field): ``strokes`` integer in
    [1, 10000], ``size`` integer in [16, 1024], ``steps`` integer in [0, 100000],
    ``relocate_every`` integer in [0, 100000], ``seed`` integer in [0, 2**63 - 1], ``lr`` in
    (0, 10], ``lam_perc``, ``lam_guide``, ``lam_shape`` in [0, 1e6], ``length_limit`` in
    [0, 10], ``radius_limit``, ``init_std`` and ``relocate_min`` in [0, 1]."""

    strokes: int = 300
    style: str = "medium"
    size: int = 128
    steps: int = 300
    lr: float = 0.05
    lam_perc: float = 1.0
    lam_guide: float = 1.0
    lam_shape: float = 1.0
    length_limit: float = 0.3
    radius_limit: float = 0.05
    init_std: float = 0.1
    seed: int = 0
    relocate_every: int = 25
    relocate_min: float = 0.001

    def __post_init__(self):
        from sketchcore.checks import check_in, check_range, check_seed

        check_in(self.style, "style", tuple(PAINT_STYLES))
        _int(self.strokes, "strokes", 1, 10000)
        _int(self.size, "size", 16, 1024)
        _int(self.steps, "steps", 0, MAX_STEPS)
        _int(self.relocate_every, "relocate_every", 0, MAX_STEPS)
        check_seed(self.seed, "seed", allow_generator=False)
        check_range(self.lr, "lr", 0.0, 10.0, lo_open=True)
        for k in ("lam_perc", "lam_guide", "lam_shape"):
            check_range(getattr(self, k), k, 0.0, 1e6)
        check_range(self.length_limit, "length_limit", 0.0, 10.0)
        for k in ("radius_limit", "init_std", "relocate_min"):
            check_range(getattr(self, k), k, 0.0, 1.0)


def _logit(p):
    p = torch.as_tensor(p).clamp(1e-4, 1 - 1e-4)
    return torch.log(p) - torch.log1p(-p)


def grid_init(target: torch.Tensor, strokes: int, *, std: float = 0.1, generator=None) -> torch.Tensor:
    """The paper's grid initialisation: ceil(sqrt T)^2 grid centres (the first T used), end
    points drawn around each centre with standard deviation ``std`` (canvas fractions), colour
    sampled from the target at the centre. Returns (T, 13) parameters in [0, 1]."""
    g = int(np.ceil(np.sqrt(strokes)))
    cy, cx = torch.meshgrid((torch.arange(g) + 0.5) / g, (torch.arange(g) + 0.5) / g, indexing="ij")
    c = torch.stack([cx.reshape(-1), cy.reshape(-1)], 1)[:strokes].to(target.dtype)
    h, w = target.shape[-2:]
    iy = (c[:, 1] * h).long().clamp(0, h - 1)
    ix = (c[:, 0] * w).long().clamp(0, w - 1)
    return _seed(c, target[0, :, iy, ix].t(), std, 0.5 / g, 0.8, generator)  # about a cell wide


def _seed(centre, rgb, std, radius, opacity, generator):
    """(k, 13) strokes: end points drawn around each centre (standard deviation ``std``), the
    middle point between them, constant radius and opacity, colour ``rgb``; clamped to [0, 1]."""
    k, dt = centre.shape[0], centre.dtype
    p0 = centre + std * torch.randn(k, 2, generator=generator, dtype=dt)
    p2 = centre + std * torch.randn(k, 2, generator=generator, dtype=dt)
    return torch.cat([p0, (p0 + p2) / 2, p2, torch.full((k, 2), radius, dtype=dt),
                      torch.full((k, 2), opacity, dtype=dt), rgb.to(dt)], 1).clamp(0, 1)


def guidance_every(style: str, strokes: int) -> int:
    """The k of "guidance on every k-th intermediate canvas" for a style and stroke count."""
    frac = PAINT_STYLES[style][0]
    return int(strokes) if frac is None else max(1, round(frac * int(strokes)))


def params_to_strokes(p: torch.Tensor, width: int, height: int):
    """(T, 13) parameters in [0, 1] -> (control (T,3,2) px, radius (T,2) px, opacity, colour)."""
    scale = torch.tensor([width, height], dtype=p.dtype, device=p.device)
    ctrl = p[:, :6].reshape(-1, 3, 2) * scale
    rad = p[:, 6:8] * max(width, height) + 0.25
    return ctrl, rad, p[:, 8:10], p[:, 10:13]


def _shape_penalty(p, kinds, length_limit, radius_limit):
    pen = p.new_zeros(())
    if "length" in kinds:
        pts = p[:, :6].reshape(-1, 3, 2)
        arc = (pts[:, 0] - pts[:, 1]).norm(dim=1) + (pts[:, 1] - pts[:, 2]).norm(dim=1)
        pen = pen + torch.relu(arc - length_limit).sum()
    if "radius" in kinds:
        pen = pen + torch.relu(p[:, 6:8].mean(1) - radius_limit).sum()
    return pen


@torch.no_grad()
def _relocate(z, opt, tgt, w, h, params, gen, backend):
    """Re-seed the strokes that barely show (see PaintParams); returns how many moved."""
    T = z.shape[0]
    ctrl, rad, op, col = params_to_strokes(torch.sigmoid(z), w, h)
    with torch.enable_grad():
        colv = col.detach().clone().requires_grad_(True)
        canvas, _ = paint_guidance(ctrl, rad, op, colv, tgt, every=T, backend=backend)
        # d sum(canvas red) / d red_s = the visible weight of stroke s, summed over pixels
        vis = torch.autograd.grad(canvas[:, 0].sum(), colv)[0][:, 0]
    dead = torch.nonzero(vis < params.relocate_min * w * h).reshape(-1).cpu()
    k = int(dead.numel())
    if k == 0:
        return 0
    err = (canvas - tgt).abs().sum(1, keepdim=True)
    err = torch.nn.functional.avg_pool2d(err, 5, 1, 2, count_include_pad=False).reshape(-1).cpu().double()
    idx = torch.multinomial(err + 1e-12, k, replacement=k > err.numel(), generator=gen)
    iy, ix = idx // w, idx % w
    cen = torch.stack([(ix + 0.5) / w, (iy + 0.5) / h], 1).float()
    rgb = tgt[0, :, iy.to(tgt.device), ix.to(tgt.device)].t().cpu()
    new = _seed(cen, rgb, 0.3 * params.init_std, 0.5 / int(np.ceil(np.sqrt(T))), 0.9, gen)
    alive = torch.ones(T, dtype=torch.bool)
    alive[dead] = False
    perm = torch.cat([torch.nonzero(alive).reshape(-1), dead]).to(z.device)
    z[dead.to(z.device)] = _logit(new).to(z)
    z.copy_(z[perm])
    st = opt.state.get(z, {})
    for key in ("exp_avg", "exp_avg_sq"):
        if key in st:
            st[key][dead.to(z.device)] = 0
            st[key].copy_(st[key][perm])
    return k


def paint_optimize(image: np.ndarray, params: PaintParams = PaintParams(), *, perceptual=None,
                   init: torch.Tensor | None = None, progress: bool = False, device=None,
                   callback=None, backend: str = "auto") -> tuple[StrokeSet, dict]:
    """Paint ``image`` (float32 RGB (H, W, 3) in [0, 1]) with ``params.strokes`` strokes.

    The photo is resized so that its longer side is ``params.size`` (aspect kept); the strokes
    are optimised there with Adam on the logits of their 13 parameters. ``init`` (T, 13) in
    [0, 1] replaces the grid initialisation (e.g. a painter network's output: then this is the
    fine-tune). ``perceptual(pred, target)`` on (1, 3, h, w) tensors adds ``lam_perc`` times it.
    ``backend`` is that of :func:`vectorize.paint_guidance` (the fused numba kernel on CPU
    where numba is installed, else torch).

    Returns:
        (strokes in pixels of the optimisation canvas with ``meta`` width/height/params, info
        with the loss history and the final L1 of the last canvas).
    """
    import cv2
    from tqdm import tqdm

    img = np.asarray(image, np.float32)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"image must be (H, W, 3), got {img.shape}")
    h0, w0 = img.shape[:2]
    s = params.size / max(h0, w0)
    w, h = max(8, round(w0 * s)), max(8, round(h0 * s))
    small = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
    dev = torch.device(device or "cpu")
    tgt = torch.from_numpy(np.ascontiguousarray(small.transpose(2, 0, 1)))[None].to(dev)
    gen = torch.Generator().manual_seed(int(params.seed))
    T = int(params.strokes)
    p0 = grid_init(tgt.cpu(), T, std=params.init_std, generator=gen) if init is None else torch.as_tensor(init)
    if p0.shape != (T, 13):
        raise ValueError(f"init must have shape ({T}, 13), got {tuple(p0.shape)}")
    z = _logit(p0.to(dev, torch.float32)).clone().requires_grad_(True)
    _, shapes, noise = PAINT_STYLES[params.style]
    every = guidance_every(params.style, T)
    opt = torch.optim.Adam([z], lr=params.lr)
    hist = []
    moved = 0
    R = int(params.relocate_every)
    for step in tqdm(range(int(params.steps)), desc="paint", disable=not progress):
        if R and step and step % R == 0 and step < 0.8 * int(params.steps):
            moved += _relocate(z, opt, tgt, w, h, params, gen, backend)
        p = torch.sigmoid(z)
        if noise > 0:
            p = torch.cat([(p[:, :6] + noise * torch.randn(T, 6, generator=gen).to(dev)), p[:, 6:]], 1)
        ctrl, rad, op, col = params_to_strokes(p, w, h)
        canvas, guide = paint_guidance(ctrl, rad, op, col, tgt, every=every, backend=backend)
        loss = params.lam_guide * guide
        if perceptual is not None and params.lam_perc > 0:
            loss = loss + params.lam_perc * perceptual(canvas, tgt)
        if shapes and params.lam_shape > 0:
            loss = loss + params.lam_shape * _shape_penalty(p, shapes, params.length_limit, params.radius_limit) / T
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        hist.append(float(loss.detach()))
        if callback is not None:
            callback(step, canvas.detach())
    with torch.no_grad():
        p = torch.sigmoid(z)
        ctrl, rad, op, col = params_to_strokes(p, w, h)
        final = rasterize(ctrl, rad, op, h, w, color=col, mode="paint")
        l1 = float((final - tgt).abs().mean())
    strokes = StrokeSet.from_torch(ctrl, rad, op.clamp(0, 1), col.clamp(0, 1))
    strokes.meta.update(width=w, height=h, kind="painting", style=params.style)
    return strokes, {"loss": hist, "l1": l1, "width": w, "height": h, "relocated": moved,
                     "params": p.detach().cpu().numpy()}


def render_painting(strokes: StrokeSet, width: int | None = None, height: int | None = None, *,
                    frames_every: int = 0, softness: float = 0.5):
    """Render a painting at any size (its strokes are scaled from ``meta`` width/height).

    Edges keep ``softness`` output pixels at any size (crisp brush edges, as the SVG draws
    them). Returns the (H, W, 3) float32 image, and with ``frames_every = k > 0`` also the
    list of canvases after every k strokes (for the painting-process animation).

    Bounds, checked before any work (ValueError naming the parameter): ``width``/``height``
    integers in [1, 16384] with at most 2**24 pixels in all (:func:`check_render_size`),
    ``frames_every`` an integer in [0, 100000] with all frames together at most 2**25 pixels,
    ``softness`` in (0, 64]."""
    from sketchcore.checks import check_range

    check_render_size(width, height)
    w0, h0 = _canvas_size(strokes, width, height)
    check_render_size(width, height, aspect=h0 / w0)
    frames_every = _int(frames_every, "frames_every", 0, MAX_STEPS)
    softness = check_range(softness, "softness", 0.0, 64.0, lo_open=True)
    if width is None and height is None:
        width, height = w0, h0
    elif height is None:
        height = max(1, round(h0 * width / w0))
    elif width is None:
        width = max(1, round(w0 * height / h0))
    if frames_every > 0:
        n_frames = -(-len(strokes) // frames_every)
        if n_frames * width * height > MAX_FRAME_PIXELS:
            raise ValueError(f"frames_every = {frames_every} gives {n_frames} frames of {width} x {height} px; "
                             f"all frames together may have at most {MAX_FRAME_PIXELS} px (raise "
                             "frames_every or lower the width)")
    sx, sy = width / w0, height / h0
    t = strokes.to_torch()
    ctrl = t["control"] * torch.tensor([sx, sy])
    rad = t["radius"] * (sx + sy) / 2
    with torch.no_grad():
        img = rasterize(ctrl, rad, t["opacity"], height, width, color=t["color"], mode="paint",
                        softness=softness)
        frames = []
        if frames_every > 0:
            n = len(strokes)
            canvas, done = None, 0
            while done < n:
                k = min(done + frames_every, n)
                sl = slice(done, k)
                canvas = rasterize(ctrl[sl], rad[sl], t["opacity"][sl], height, width, color=t["color"][sl],
                                   mode="paint", background=canvas[0] if canvas is not None else None,
                                   softness=softness)
                frames.append(canvas[0].permute(1, 2, 0).numpy().clip(0, 1))
                done = k
    out = img[0].permute(1, 2, 0).numpy().clip(0, 1).astype(np.float32)
    return (out, frames) if frames_every > 0 else out


def _outline(ctrl, r0, r1, n=24):
    """Polygon (x, y) around a variable-width quadratic Bézier, round caps included."""
    t = np.linspace(0, 1, n)[:, None]
    p = (1 - t) ** 2 * ctrl[0] + 2 * (1 - t) * t * ctrl[1] + t**2 * ctrl[2]
    d = 2 * (1 - t) * (ctrl[1] - ctrl[0]) + 2 * t * (ctrl[2] - ctrl[1])
    nd = np.linalg.norm(d, axis=1, keepdims=True)
    fallback = ctrl[2] - ctrl[0]
    if np.linalg.norm(fallback) < 1e-9:
        fallback = np.array([1.0, 0.0])
    d = np.where(nd > 1e-9, d / np.maximum(nd, 1e-9), fallback / np.linalg.norm(fallback))
    nrm = np.stack([-d[:, 1], d[:, 0]], 1)
    r = (r0 + (r1 - r0) * t)
    left, right = p + nrm * r, p - nrm * r
    a_end = np.arctan2(nrm[-1, 1], nrm[-1, 0])
    a_start = np.arctan2(nrm[0, 1], nrm[0, 0])
    cap = np.linspace(0, np.pi, 8)[1:-1]
    end_cap = p[-1] + r1 * np.stack([np.cos(a_end - cap), np.sin(a_end - cap)], 1)
    start_cap = p[0] + r0 * np.stack([np.cos(a_start + np.pi - cap), np.sin(a_start + np.pi - cap)], 1)
    return np.vstack([left, end_cap, right[::-1], start_cap])


def painting_svg(strokes: StrokeSet, width: int | None = None, height: int | None = None,
                 precision: int = 2) -> str:
    """SVG of a painting: one filled shape per stroke (its outline follows the varying radius,
    round caps), in order, with its colour; opacity varying from start to end is a linear
    gradient along the stroke. ``viewBox`` in the painting's pixels, drawn at width x height
    (integers in [1, 16384], at most 2**24 px in all, as :func:`render_painting`);
    ``precision``: decimals of the coordinates, an integer in [0, 8]."""
    check_render_size(width, height)
    w0, h0 = _canvas_size(strokes)
    precision = _int(precision, "precision", 0, 8)
    width = width or w0
    height = height or max(1, round(h0 * width / w0))
    check_render_size(width, height)
    f = f"{{:.{precision}f}}"
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {w0} {h0}">', '<rect width="100%" height="100%" fill="#ffffff"/>', "<defs>"]
    body = []
    for i in range(len(strokes)):
        c = strokes.control[i].astype(np.float64)
        r0, r1 = (float(x) for x in strokes.radius[i])
        o0, o1 = (float(x) for x in np.clip(strokes.opacity[i], 0, 1))
        rgb = "#" + "".join(f"{int(round(float(v) * 255)):02x}" for v in np.clip(strokes.color[i], 0, 1))
        pts = _outline(c, r0, r1)
        d = "M" + " L".join(f"{f.format(x)} {f.format(y)}" for x, y in pts) + " Z"
        if abs(o0 - o1) > 0.02:
            out.append(f'<linearGradient id="g{i}" gradientUnits="userSpaceOnUse" x1="{f.format(c[0, 0])}" '
                       f'y1="{f.format(c[0, 1])}" x2="{f.format(c[2, 0])}" y2="{f.format(c[2, 1])}">'
                       f'<stop offset="0" stop-color="{rgb}" stop-opacity="{o0:.3f}"/>'
                       f'<stop offset="1" stop-color="{rgb}" stop-opacity="{o1:.3f}"/></linearGradient>')
            body.append(f'<path d="{d}" fill="url(#g{i})"/>')
        else:
            body.append(f'<path d="{d}" fill="{rgb}" fill-opacity="{(o0 + o1) / 2:.3f}"/>')
    out.append("</defs>")
    return "\n".join(out + body + ["</svg>"]) + "\n"
