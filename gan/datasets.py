"""The training data of every network in ``gan``: each source gives a list of :class:`Pair`
(photo, outline target?, tone target?).

Sources (each a list of :class:`Pair`, read through path arguments, never copied):

* :func:`bsds_pairs` — BSDS500 photos with the *mean of all annotators'* boundary maps as the
  soft outline target (the fraction of people who drew a boundary there).
* :func:`cufs_pairs` — CUFS face photos with the artist's pencil sketch as the tone target;
  a seeded hold-out of the 88 pairs is kept apart for validation.
* :func:`synthetic_pairs` — pyvista renders written by ``python -m gan.synth`` (silhouettes
  and creases as outline, white-material shading as tone).
* :func:`pencil_pairs` — any photo folder, with ``filters.pencil`` as a weak tone target.
* :func:`folder_pairs` — a plain ``photos/`` + ``sketches/`` folder (same file stems) so that
  users can train their own style.

Every image is read with :func:`sketchcore.load_image` (EXIF orientation, 16-bit, palette,
transparency on white paper, CMYK), the same reader as the user's photos at inference time.

Who reads what: the v1 translator all of them (:class:`gan.CropDataset` crops them), the
outline network's tone and line heads the CUFS pairs (:func:`cufs_pairs`, :func:`cufs_holdout`)
and the renders, the painter plain photo folders (:func:`image_files`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sketchcore import load_image

__all__ = ["Pair", "image_files", "bsds_pairs", "cufs_pairs", "cufs_split", "cufs_holdout", "synthetic_pairs",
           "pencil_pairs", "folder_pairs"]

_IMG = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")


@dataclass
class Pair:
    """One training photo (float32 RGB (H, W, 3)) with optional ink targets (H, W)."""

    photo: np.ndarray
    outline: np.ndarray | None = None
    tone: np.ndarray | None = None
    name: str = ""


def image_files(folder) -> list[Path]:
    """The image files (by extension) directly in ``folder``, sorted; FileNotFoundError if it
    is not a folder."""
    d = Path(folder)
    if not d.is_dir():
        raise FileNotFoundError(f"not a folder: {d}")
    return sorted(p for p in d.iterdir() if p.suffix.lower() in _IMG)


def bsds_pairs(root, split: str = "train", limit: int | None = None) -> list[Pair]:
    """BSDS500 ``images/<split>`` with outline = mean over annotators of ``Boundaries``."""
    from scipy.io import loadmat

    root = Path(root)
    gt_dir = root / "groundTruth" / split
    imgs = image_files(root / "images" / split)
    if not gt_dir.is_dir():
        raise FileNotFoundError(f"{root} is not a BSDS500 root: missing {gt_dir}")
    out = []
    for p in imgs[:limit]:
        m = gt_dir / f"{p.stem}.mat"
        if not m.exists():
            continue
        gt = loadmat(str(m))["groundTruth"]
        b = np.mean([gt[0, j]["Boundaries"][0, 0].astype(np.float32) for j in range(gt.shape[1])], 0)
        out.append(Pair(load_image(p), outline=b.astype(np.float32), name=f"bsds/{p.stem}"))
    if not out:
        raise FileNotFoundError(f"no BSDS500 images with ground truth in {root}/images/{split}")
    return out


def cufs_split(root, holdout: int = 18, seed: int = 0) -> tuple[list[str], list[str]]:
    """Seeded split of the CUFS pair ids into (train ids, held-out ids)."""
    ids = sorted(p.stem for p in image_files(Path(root) / "train" / "photos")
                 if (Path(root) / "train" / "sketches" / p.name).exists())
    if not ids:
        raise FileNotFoundError(f"no CUFS pairs in {root}/train/photos + sketches")
    perm = np.random.default_rng(seed).permutation(len(ids))
    held = sorted(ids[i] for i in perm[:holdout])
    return [i for i in ids if i not in set(held)], held


def cufs_holdout(root, frac: float = 0.2, seed: int = 0) -> int:
    """How many pairs of a CUFS-layout subset are held apart: ``frac`` of them, rounded, at
    least one (0 when ``frac`` is 0): 18 of the 88 CUHK student pairs, 16 of the 80 AR, 20 of
    the 100 XM2VTS at the default fifth."""
    if frac <= 0:
        return 0
    return max(1, int(round(frac * sum(len(x) for x in cufs_split(root, 0, seed)))))


def cufs_pairs(root, part: str = "train", holdout: int = 18, seed: int = 0) -> list[Pair]:
    """CUFS photo -> artist sketch pairs; tone target = 1 - sketch (ink). ``part`` is
    ``"train"`` or ``"val"`` (the held-out pairs of :func:`cufs_split`)."""
    train, held = cufs_split(root, holdout, seed)
    ids = {"train": train, "val": held}[part]
    d = Path(root) / "train"
    out = []
    for i in ids:
        ph = next((d / "photos").glob(f"{i}.*"))
        sk = next((d / "sketches").glob(f"{i}.*"))
        photo, sketch = load_image(ph), load_image(sk, mode="gray")
        if sketch.shape != photo.shape[:2]:
            import cv2

            sketch = cv2.resize(sketch, photo.shape[1::-1], interpolation=cv2.INTER_AREA)
        out.append(Pair(photo, tone=(1.0 - sketch).astype(np.float32), name=f"cufs/{i}"))
    return out


def synthetic_pairs(folder) -> list[Pair]:
    """Renders of ``python -m gan.synth``: ``photos/``, ``outline/`` and ``tone/`` (ink PNGs)."""
    d = Path(folder)
    out = []
    for p in image_files(d / "photos"):
        o, t = d / "outline" / f"{p.stem}.png", d / "tone" / f"{p.stem}.png"
        if o.exists() and t.exists():
            out.append(Pair(load_image(p), outline=1.0 - load_image(o, mode="gray"),
                            tone=1.0 - load_image(t, mode="gray"), name=f"synth/{p.stem}"))
    if not out:
        raise FileNotFoundError(f"no synthetic renders in {d} (make them with python -m gan.synth --out {d})")
    return out


def pencil_pairs(folder, limit: int | None = None, rng=0) -> list[Pair]:
    """Any photo folder with the procedural pencil drawing (``filters.pencil``) as tone."""
    import filters

    out = []
    for k, p in enumerate(image_files(folder)[:limit]):
        photo = load_image(p)
        out.append(Pair(photo, tone=filters.pencil(photo, rng=(rng, k) if isinstance(rng, int) else rng),
                        name=f"pencil/{p.stem}"))
    return out


def folder_pairs(folder, target: str = "tone") -> list[Pair]:
    """A paired folder ``photos/<stem>.*`` + ``sketches/<stem>.*``; the sketch (dark lines on
    light paper) becomes the ``target`` head's ink (``"tone"`` or ``"outline"``)."""
    if target not in ("tone", "outline"):
        raise ValueError(f"target must be 'tone' or 'outline', got {target!r}")
    d = Path(folder)
    sketches = {p.stem: p for p in image_files(d / "sketches")}
    out = []
    for p in image_files(d / "photos"):
        if p.stem not in sketches:
            continue
        photo, sk = load_image(p), load_image(sketches[p.stem], mode="gray")
        if sk.shape != photo.shape[:2]:
            raise ValueError(f"{sketches[p.stem]}: size {sk.shape[::-1]} differs from its photo {photo.shape[1::-1]}")
        out.append(Pair(photo, **{target: (1.0 - sk).astype(np.float32)}, name=f"folder/{p.stem}"))
    if not out:
        raise FileNotFoundError(f"no photo/sketch pairs with matching names in {d}/photos and {d}/sketches")
    return out
