"""Synthetic training pairs rendered with pyvista: photo-like renders of 3D scenes with exact
outline (silhouette + crease) and tone (shading) targets.

Each scene has 1-4 objects (primitives and the meshes pyvista ships offline: airplane, ant,
nut, globe, ...), random materials (colour, specular, smooth or flat shading), procedural
textures (stripes, checks, noise) that the network must learn to *ignore*, random lights and a
random textured background. Three renders per scene from the same camera:

1. the "photo" (textured, coloured, lit, on the background);
2. the tone target: every object white and untextured under the same lights (shading only),
   on white paper;
3. a normal-coded render (unlit, per-point normals as colour), from which creases are found
   where the normal turns by more than ``crease_deg``; silhouettes are depth discontinuities
   and the object/background boundary.

    python -m gan.synth --out data/synth --n 300 --size 256 --seed 0

writes ``photos/``, ``outline/`` and ``tone/`` (ink PNGs: white = paper); the same seed gives
the same scenes.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

__all__ = ["render_scene", "write_dataset"]


def _pyvista():
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        import pyvista as pv
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError("synthetic data needs pyvista: pip install 'sketchify[synth]'") from e
    pv.OFF_SCREEN = True
    return pv


def _meshes(pv):
    from pyvista import examples

    def shipped(name):
        def f():
            m = getattr(examples, name)()
            return m.extract_surface(algorithm=None).triangulate() if hasattr(m, "extract_surface") else m
        return f

    return [
        lambda: pv.Sphere(theta_resolution=40, phi_resolution=40),
        lambda: pv.Cube(),
        lambda: pv.Cylinder(resolution=40),
        lambda: pv.Cone(resolution=40),
        lambda: pv.ParametricTorus(),
        lambda: pv.Box(level=1).triangulate(),
        lambda: pv.ParametricEllipsoid(1.0, 0.6, 0.4),
        lambda: pv.Icosahedron(),
        shipped("load_airplane"),
        shipped("load_ant"),
        shipped("load_nut"),
        shipped("load_globe"),
    ]


def _texture(rng, size=128):
    kind = rng.integers(0, 3)
    yy, xx = np.mgrid[0:size, 0:size] / size
    f = rng.uniform(3, 14)
    if kind == 0:
        v = 0.5 + 0.5 * np.sin(2 * np.pi * f * (xx * np.cos(rng.uniform(0, np.pi)) + yy * np.sin(rng.uniform(0, np.pi))))
    elif kind == 1:
        v = ((np.floor(xx * f) + np.floor(yy * f)) % 2).astype(float)
    else:
        from scipy.ndimage import gaussian_filter

        v = gaussian_filter(rng.random((size, size)), rng.uniform(1, 4))
        v = (v - v.min()) / (np.ptp(v) + 1e-9)
    c0, c1 = rng.uniform(0, 1, 3), rng.uniform(0, 1, 3)
    img = (c0[None, None] * (1 - v[..., None]) + c1[None, None] * v[..., None]) * 255
    return img.astype(np.uint8)


def _edges(depth, normals, fg, crease_deg):
    """Silhouettes (depth jumps, object boundary) and creases (normal turns) as a 0/1 map."""
    h, w = fg.shape
    out = np.zeros((h, w), bool)
    d = np.where(fg, depth, np.nan)
    scale = np.nanmax(d) - np.nanmin(d) if fg.any() else 1.0
    n = normals.astype(np.float32) / 127.5 - 1.0
    n /= np.linalg.norm(n, axis=2, keepdims=True) + 1e-6
    cos_lim = np.cos(np.deg2rad(crease_deg))
    for dy, dx in ((0, 1), (1, 0)):
        a_fg, b_fg = fg[: h - dy, : w - dx], fg[dy:, dx:]
        boundary = a_fg != b_fg
        both = a_fg & b_fg
        dd = np.abs(d[: h - dy, : w - dx] - d[dy:, dx:])
        jump = both & (np.nan_to_num(dd) > 0.02 * (scale + 1e-9))
        cosn = (n[: h - dy, : w - dx] * n[dy:, dx:]).sum(-1)
        crease = both & (cosn < cos_lim)
        e = boundary | jump | crease
        out[: h - dy, : w - dx] |= e
    return out


def render_scene(seed: int, size: int = 256, crease_deg: float = 35.0):
    """Render one scene. Returns (photo (H, W, 3) float32 [0, 1], outline ink (H, W) {0, 1},
    tone ink (H, W) [0, 1]) — deterministic for a seed."""
    pv = _pyvista()
    rng = np.random.default_rng(seed)
    makers = _meshes(pv)
    objs = []
    for _ in range(int(rng.integers(1, 5))):
        m = makers[int(rng.integers(0, len(makers)))]()
        m = m.triangulate() if hasattr(m, "triangulate") else m
        b = np.array(m.bounds).reshape(3, 2)
        m = m.translate(-b.mean(1), inplace=False)
        m = m.scale(rng.uniform(0.6, 1.4) / (np.ptp(b, axis=1).max() + 1e-9), inplace=False)
        m = m.rotate_x(rng.uniform(0, 360), inplace=False).rotate_y(rng.uniform(0, 360), inplace=False)
        m = m.translate(rng.uniform(-0.8, 0.8, 3) * [1, 1, 0.5], inplace=False)
        m = m.compute_normals(split_vertices=True, feature_angle=crease_deg, inplace=False)
        if "Texture Coordinates" not in m.point_data:
            m = m.texture_map_to_sphere(inplace=False)
        objs.append(m)
    cam_pos = rng.uniform(-1, 1, 3)
    cam_pos = 4.0 * cam_pos / (np.linalg.norm(cam_pos) + 1e-9)
    lights = [(rng.uniform(-5, 5, 3), rng.uniform(0.5, 1.0)) for _ in range(int(rng.integers(1, 3)))]

    def plotter():
        p = pv.Plotter(off_screen=True, window_size=(size, size), lighting="none")
        p.camera_position = [tuple(cam_pos), (0, 0, 0), (0, 0, 1) if abs(cam_pos[2]) < 3.5 else (0, 1, 0)]
        return p

    def add_lights(p):
        for pos, inten in lights:
            p.add_light(pv.Light(position=tuple(pos), focal_point=(0, 0, 0), intensity=inten))

    # 1) photo
    p = plotter()
    add_lights(p)
    bg = _texture(rng, 64)
    for m in objs:
        kw = dict(color=rng.uniform(0.1, 1.0, 3), specular=rng.uniform(0, 0.6), smooth_shading=bool(rng.integers(0, 2)),
                  ambient=0.15)
        if rng.random() < 0.6:
            kw["texture"] = pv.numpy_to_texture(_texture(rng))
            kw.pop("color")
        p.add_mesh(m, **kw)
    p.set_background(tuple(rng.uniform(0, 1, 3)))
    photo = np.asarray(p.screenshot(return_img=True), np.float32)[..., :3] / 255.0
    depth = p.get_image_depth(fill_value=np.nan)
    p.close()
    # texture the background with a stripe/noise pattern where no object is
    fg = np.isfinite(depth)
    import cv2

    bgi = cv2.resize(bg, (size, size), interpolation=cv2.INTER_LINEAR).astype(np.float32) / 255.0
    photo = np.where(fg[..., None], photo, 0.5 * bgi + 0.5 * photo)
    # 2) tone: white matte objects, same lights, white paper
    p = plotter()
    add_lights(p)
    for m in objs:
        p.add_mesh(m, color="white", smooth_shading=True, ambient=0.25, diffuse=0.9, specular=0.0)
    p.set_background("white")
    shade = np.asarray(p.screenshot(return_img=True), np.float32)[..., :3].mean(-1) / 255.0
    p.close()
    # 3) normals as colours, unlit
    p = plotter()
    for m in objs:
        rgb = ((m.point_data["Normals"] + 1.0) * 127.5).clip(0, 255).astype(np.uint8)
        m = m.copy()
        m.point_data["rgb"] = rgb
        p.add_mesh(m, scalars="rgb", rgb=True, lighting=False, smooth_shading=False)
    p.set_background("black")
    nimg = np.asarray(p.screenshot(return_img=True))[..., :3]
    p.close()
    from skimage.morphology import thin

    # one-pixel lines, like the human boundaries of BSDS500 (grazing surfaces give wide bands)
    outline = thin(_edges(depth, nimg, fg, crease_deg)).astype(np.float32)
    tone = np.where(fg, 1.0 - shade, 0.0).astype(np.float32)
    return np.clip(photo, 0, 1).astype(np.float32), outline, np.clip(tone, 0, 1)


def write_dataset(out, n: int = 300, size: int = 256, seed: int = 0, progress: bool = True) -> Path:
    """Render ``n`` scenes (scene k uses seed ``(seed, k)``) into ``out/{photos,outline,tone}``."""
    from PIL import Image
    from tqdm import tqdm

    out = Path(out)
    for sub in ("photos", "outline", "tone"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    for k in tqdm(range(n), desc="scenes", disable=not progress):
        photo, outline, tone = render_scene(int(np.random.SeedSequence([seed, k]).generate_state(1)[0]), size)
        name = f"{k:05d}.png"
        Image.fromarray((photo * 255 + 0.5).astype(np.uint8)).save(out / "photos" / name)
        Image.fromarray(((1 - outline) * 255 + 0.5).astype(np.uint8)).save(out / "outline" / name)
        Image.fromarray(((1 - tone) * 255 + 0.5).astype(np.uint8)).save(out / "tone" / name)
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="python -m gan.synth", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    if a.n < 1 or a.size < 32:
        ap.error("--n must be >= 1 and --size >= 32")
    write_dataset(a.out, a.n, a.size, a.seed)


if __name__ == "__main__":
    main()
