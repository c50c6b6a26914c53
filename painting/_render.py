"""A painting at any size: raster render, painting-process frames and GIF, and SVG."""

from __future__ import annotations

import numpy as np
import torch

from vectorize import StrokeSet, rasterize
from vectorize.bezier import derivative, evaluate

from ._brushes import MAX_FRAME_PIXELS, MAX_RENDER_SIDE, MAX_STEPS, _int, check_render_size

__all__ = ["render_painting", "painting_svg", "animation_gif", "resolve_texture"]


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


def _output_size(w0, h0, width, height) -> tuple[int, int]:
    """The render size: as given, the other side from the painting's aspect, or its own size."""
    if width is None and height is None:
        return w0, h0
    if height is None:
        return width, max(1, round(h0 * width / w0))
    if width is None:
        return max(1, round(w0 * height / h0)), height
    return width, height


def _check_frames(n_strokes, frames_every, width, height) -> None:
    if frames_every > 0:
        n_frames = -(-n_strokes // frames_every)
        if n_frames * width * height > MAX_FRAME_PIXELS:
            raise ValueError(f"frames_every = {frames_every} gives {n_frames} frames of {width} x {height} px; "
                             f"all frames together may have at most {MAX_FRAME_PIXELS} px (raise "
                             "frames_every or lower the width)")


def _canvas(ctrl, rad, opacity, color, height, width, softness, background=None):
    """The paint canvas (1, 3, H, W) of strokes in output pixels: the fused numba kernel of
    :func:`painting.paint_guidance` where numba is installed (the same canvas up to float
    rounding, 10-15x faster than :func:`vectorize.rasterize` on 2,000 strokes at 1,024 px),
    else :func:`vectorize.rasterize`."""
    from ._guidance import _numba_available, paint_guidance

    if _numba_available() and ctrl.shape[0]:
        dummy = torch.zeros(1, 3, height, width, dtype=ctrl.dtype)
        canvas, _ = paint_guidance(ctrl, rad, opacity, color, dummy, every=ctrl.shape[0], softness=softness,
                                   background=background, backend="numba")
        return canvas
    return rasterize(ctrl, rad, opacity, height, width, color=color, mode="paint", background=background,
                     softness=softness)


def _frames(ctrl, rad, t, width, height, frames_every, softness) -> list:
    """The canvases (H, W, 3) after every ``frames_every`` strokes (the last one included)."""
    n = ctrl.shape[0]
    frames, canvas, done = [], None, 0
    while done < n:
        k = min(done + frames_every, n)
        sl = slice(done, k)
        canvas = _canvas(ctrl[sl], rad[sl], t["opacity"][sl], t["color"][sl], height, width, softness,
                         background=canvas[0] if canvas is not None else None)
        frames.append(canvas[0].permute(1, 2, 0).numpy().clip(0, 1))
        done = k
    return frames


def resolve_texture(texture):
    """None, a procedural texture's name (``painting.TEXTURES``), a texture file's path (a
    :class:`pathlib.Path`) or a (shade, alpha) pair -> None or a checked (shade, alpha) pair."""
    from pathlib import Path

    from ._texture import TEXTURES, check_texture, load_texture, make_texture

    if texture is None or (isinstance(texture, str) and texture == "none"):
        return None
    if isinstance(texture, str):
        if texture not in TEXTURES:
            raise ValueError(f"texture must be 'none', one of {', '.join(TEXTURES)}, a texture file's path "
                             f"or a (shade, alpha) pair, got {texture!r}")
        return make_texture(texture)
    if isinstance(texture, Path):
        return load_texture(texture)
    try:
        shade, alpha = texture
    except (TypeError, ValueError):
        raise ValueError("texture must be 'none', a name, a Path or a (shade, alpha) pair") from None
    return check_texture(shade, alpha)


def render_painting(strokes: StrokeSet, width: int | None = None, height: int | None = None, *,
                    frames_every: int = 0, softness: float = 0.5, texture=None, texture_strength: float = 1.0):
    """Render a painting at any size (its strokes are scaled from ``meta`` width/height).

    Edges keep ``softness`` output pixels at any size (crisp brush edges, as the SVG draws
    them). Returns the (H, W, 3) float32 image, and with ``frames_every = k > 0`` also the
    list of canvases after every k strokes (for the painting-process animation).

    Bounds, checked before any work (ValueError naming the parameter): ``width``/``height``
    integers in [1, 16384] with at most 2**24 pixels in all (:func:`check_render_size`),
    ``frames_every`` an integer in [0, 100000] with all frames together at most 2**25 pixels,
    ``softness`` in (0, 64].

    ``texture`` (:func:`resolve_texture`: ``"oil"``, ``"impasto"``, ``"knife"``, a file's
    :class:`~pathlib.Path` or a (shade, alpha) pair) maps a paint texture onto every stroke by a
    thin-plate spline (:mod:`painting._texture`), ``texture_strength`` in [0, 1]; the process
    frames stay flat."""
    from sketchcore.checks import check_range

    check_render_size(width, height)
    w0, h0 = _canvas_size(strokes, width, height)
    check_render_size(width, height, aspect=h0 / w0)
    frames_every = _int(frames_every, "frames_every", 0, MAX_STEPS)
    softness = check_range(softness, "softness", 0.0, 64.0, lo_open=True)
    texture_strength = check_range(texture_strength, "texture_strength", 0.0, 1.0)
    tex = resolve_texture(texture)
    width, height = _output_size(w0, h0, width, height)
    _check_frames(len(strokes), frames_every, width, height)
    sx, sy = width / w0, height / h0
    t = strokes.to_torch()
    ctrl = t["control"] * torch.tensor([sx, sy])
    rad = t["radius"] * (sx + sy) / 2
    with torch.no_grad():
        if tex is None:
            img = _canvas(ctrl, rad, t["opacity"], t["color"], height, width, softness)
            out = img[0].permute(1, 2, 0).numpy().clip(0, 1).astype(np.float32)
        else:
            from ._texture import render_textured

            out = render_textured(ctrl.numpy(), rad.numpy(), t["opacity"].numpy(), t["color"].numpy(), height, width,
                                  texture=tex, softness=softness, strength=texture_strength)
        frames = _frames(ctrl, rad, t, width, height, frames_every, softness) if frames_every > 0 else []
    return (out, frames) if frames_every > 0 else out


def animation_gif(frames, *, hold: int = 5, duration_ms: int = 80) -> bytes:
    """A looping GIF of the painting process from float RGB frames (H, W, 3) in [0, 1], the
    last frame held ``hold`` more times."""
    import io

    from PIL import Image

    ims = [Image.fromarray((np.clip(f, 0, 1) * 255 + 0.5).astype(np.uint8)) for f in frames]
    ims += [ims[-1]] * hold  # hold the finished painting
    buf = io.BytesIO()
    ims[0].save(buf, format="GIF", save_all=True, append_images=ims[1:], duration=duration_ms, loop=0)
    return buf.getvalue()


def _outline(ctrl, r0, r1, n=24):
    """Polygon (x, y) around a variable-width quadratic Bézier, round caps included."""
    t = np.linspace(0, 1, n)
    p = evaluate(ctrl, t)
    d = derivative(ctrl, t, basis="bernstein")
    nd = np.linalg.norm(d, axis=1, keepdims=True)
    fallback = ctrl[2] - ctrl[0]
    if np.linalg.norm(fallback) < 1e-9:
        fallback = np.array([1.0, 0.0])
    d = np.where(nd > 1e-9, d / np.maximum(nd, 1e-9), fallback / np.linalg.norm(fallback))
    nrm = np.stack([-d[:, 1], d[:, 0]], 1)
    t = t[:, None]
    r = (r0 + (r1 - r0) * t)
    left, right = p + nrm * r, p - nrm * r
    a_end = np.arctan2(nrm[-1, 1], nrm[-1, 0])
    a_start = np.arctan2(nrm[0, 1], nrm[0, 0])
    cap = np.linspace(0, np.pi, 8)[1:-1]
    end_cap = p[-1] + r1 * np.stack([np.cos(a_end - cap), np.sin(a_end - cap)], 1)
    start_cap = p[0] + r0 * np.stack([np.cos(a_start + np.pi - cap), np.sin(a_start + np.pi - cap)], 1)
    return np.vstack([left, end_cap, right[::-1], start_cap])


def _svg_stroke(i, strokes, f) -> tuple[str | None, str]:
    """The gradient definition (None for a constant opacity) and the path of stroke ``i``."""
    c = strokes.control[i].astype(np.float64)
    r0, r1 = (float(x) for x in strokes.radius[i])
    o0, o1 = (float(x) for x in np.clip(strokes.opacity[i], 0, 1))
    rgb = "#" + "".join(f"{int(round(float(v) * 255)):02x}" for v in np.clip(strokes.color[i], 0, 1))
    d = "M" + " L".join(f"{f.format(x)} {f.format(y)}" for x, y in _outline(c, r0, r1)) + " Z"
    if abs(o0 - o1) > 0.02:
        grad = (f'<linearGradient id="g{i}" gradientUnits="userSpaceOnUse" x1="{f.format(c[0, 0])}" '
                f'y1="{f.format(c[0, 1])}" x2="{f.format(c[2, 0])}" y2="{f.format(c[2, 1])}">'
                f'<stop offset="0" stop-color="{rgb}" stop-opacity="{o0:.3f}"/>'
                f'<stop offset="1" stop-color="{rgb}" stop-opacity="{o1:.3f}"/></linearGradient>')
        return grad, f'<path d="{d}" fill="url(#g{i})"/>'
    return None, f'<path d="{d}" fill="{rgb}" fill-opacity="{(o0 + o1) / 2:.3f}"/>'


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
        grad, path = _svg_stroke(i, strokes, f)
        if grad is not None:
            out.append(grad)
        body.append(path)
    out.append("</defs>")
    return "\n".join(out + body + ["</svg>"]) + "\n"
