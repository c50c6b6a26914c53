"""End-to-end fine-tuning of the line head through the soft SDF rasterizer (issue 32): the
network sees its own drawn strokes, corrected against the artist.

Usage (the measured run; ``/tmp/e2e/start.pt`` an edges checkpoint with a line head, e.g. from
:func:`gan.export_lines`)::

    python -m gan.train_lines_e2e --cufs ../shared/data/cufs_student,../shared/data/cufs_more/ar,../shared/data/cufs_more/xm2vts \\
        --edges /tmp/e2e/start.pt --out /tmp/e2e/runA --steps 100 --ship /tmp/e2e/e2e.pt
    python -m gan.train_lines_e2e ... --e2e-weight 0 --out /tmp/e2e/runB --ship /tmp/e2e/control.pt
    python -c "from gan import export_lines; export_lines('checkpoints/lines_v1/last.pt', '/tmp/e2e/start.pt')"  # the start

Run it again with the same ``--out`` to resume from ``last.pt`` (head, optimiser, step, random
state); ``--steps`` may be raised to go on.

Design (the alternating route; the choice and why):

Tracing and fitting (:func:`vectorize.trace_paths`, :func:`vectorize.fit_paths`: skeletons,
graph walks, nlopt) are not differentiable, so gradients cannot flow from the strokes' pixels
back through them to the map. Each step therefore alternates, per training face crop:

1. **Draw**: the line head's map (no gradient) is drawn the way the project scores it
   (:func:`filters.draw_lines` at ``draw_low``/``draw_high``, one-pixel centerlines), traced
   and fitted into quadratic Béziers of radius ``radius`` (the scorer's pen width).
2. **Correct**: those strokes are refined against the artist's line target
   (:func:`gan.line_target` of the sketch) through the soft SDF rasterizer
   (:func:`vectorize.refine`: L1 on the rasterized ink, length and curvature regularizers,
   ``refine_steps`` Adam steps on the control points), and strokes that mostly draw on the
   artist's paper are pruned (``prune_below``). The refined set is rasterized: ``R``.
3. **Teach**: the head is trained toward ``R`` (class-balanced soft BCE + ``w_dice`` x Dice, as
   :func:`gan.edges.losses.line_loss`) *only near its own strokes* (within ``band`` px of the
   strokes before or after refinement: where the drawing drew; elsewhere ``R`` knows nothing
   -- a line the tracer never found is absent from ``R`` but not wrong to draw), with weight
   ``e2e_weight``, added to the ordinary line-target loss on the whole crop (so the head does
   not drift and keeps its recall).

``direct_weight`` adds the direct route: the traced strokes (geometry fixed) rasterized with
their opacity at each end taken from the head's map at that point (bilinear, with gradient),
L1 against the artist target, so the rasterizer's gradient reaches the head at the sampled
points (a stroke-level precision signal). ``e2e_weight 0`` and ``direct_weight 0`` is the
plain line-head training on the same face crops, the same schedule and the same random
stream: the matched control.

Data: crops of the CUFS *training* pairs only (the held-apart fifth of each subset,
:func:`gan.edges.line_data.cufs_faces` with the same seed, is never seen), faces ``face_min`` ..
``face_max`` px wide, small rotation, flips, the line head's photometric jitter. The encoder,
the boundary head and the tone head stay bit for bit the same.

Measured (2026-12-19; 1 CPU thread each on a busy 2-core machine; start: the head of the
``checkpoints/lines_v1`` run at its step 900, via :func:`gan.export_lines`; 100 steps each,
batch 4, crop 128, lr 5e-4 (10 warm-up steps) cosine to 1e-5, seed 0, the same crops in both
arms; e2e: ``e2e_images 2``, ``refine_steps 10``, ``e2e_weight 1``; control: ``--e2e-weight 0``).
Edge F against the artist on the 54 held-apart pairs (18 student, 16 AR, 20 XM2VTS), raster =
:func:`gan.edges.line_data.score_held_apart` (the drawn map), vector = :func:`score_vector_held_apart`
(the same map's traced strokes, rasterized)::

    subset@size      start    control   e2e     | vector: start  control  e2e
    cufs_student@1   0.7148   0.7228    0.7096  |         0.7133  0.7237  0.7108
    cufs_student@0.5 0.7690   0.7674    0.7598  |         0.7672  0.7697  0.7643
    ar@1             0.6777   0.6751    0.6688  |         0.6784  0.6752  0.6688
    ar@0.5           0.7644   0.7524    0.7607  |         0.7629  0.7530  0.7561
    xm2vts@1         0.6776   0.7153    0.7071  |         0.6722  0.7096  0.6991
    xm2vts@0.5       0.7626   0.7729    0.7692  |         0.7653  0.7727  0.7711
    mean             0.7277   0.7343    0.7292  |         0.7266  0.7340  0.7284

    seconds a step (busy machine): control 1.8; e2e 7.5-11.5 (trace + fit + 10 refine steps of
    2 crops: about 2 s a crop)

The end-to-end term did not help: at the same steps it is below the plain control in 5 of the
6 cells (raster and vector alike; mean -0.005) at 4-6x the cost a step, so per CPU minute it is
clearly worse. One seed and 16-20 faces a cell (differences under ~0.01 are within noise), a
short run from a mid-training head: a direction, not a verdict on every setting. Likely why:
the refined strokes ``R`` are thin constant-width curves where the head already draws, so near
its strokes the e2e term mostly re-teaches what the line target says (the ordinary loss rose,
bce 0.545 vs 0.510 at step 100: the two targets pull apart) and adds nothing where the drawing
misses lines. The option stays, as its own entry (nothing ships from it); the direct route (``direct_weight``) is
implemented and tested but was not measured.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from .._training import (CheckpointError, JsonlLog, StepMeter, load_training_state, lr_at, read_checkpoint,
                         require_at_least, require_in_range, require_positive, run_main, save_checkpoint,
                         write_config)
from .checkpoint import load_edges, save_edges
from .line_data import cufs_faces, held_apart_scores, line_target, photo_jitter
from .losses import line_loss, soft_bce, soft_dice
from .predict import predict_heads

__all__ = ["E2ETrainConfig", "train_lines_e2e", "FaceCrops", "draw_strokes", "e2e_terms", "export_lines_e2e",
           "score_vector_held_apart", "main"]

_FORMAT = "sketchify-lines-e2e-train"


@dataclass
class E2ETrainConfig:
    """Everything the end-to-end run depends on (saved in every checkpoint and as config.json)."""

    cufs: str = ""          # comma-separated CUFS-layout roots (ROOT/train/{photos,sketches})
    edges: str = ""         # an outline checkpoint WITH a line head (the start; encoder frozen)
    out: str = ""
    ship: str = ""          # write the network with the fine-tuned line head here at the end
    steps: int = 150
    batch: int = 4
    crop: int = 128
    lr: float = 5e-4
    lr_min: float = 1e-5
    warmup: int = 10
    weight_decay: float = 1e-4
    holdout_frac: float = 0.2
    seed: int = 0
    threads: int = 1
    face_min: float = 50.0   # face width (px) in the crops: the held-apart faces are ~120 px
    face_max: float = 200.0  # at full size and ~60 px at half
    rotate: float = 8.0
    sigma: float = 6.0
    contrast: float = 0.12
    w_dice: float = 1.0
    # the end-to-end terms
    e2e_weight: float = 1.0      # weight of the loss toward the refined strokes (0: off)
    direct_weight: float = 0.0   # weight of the direct route (0: off)
    e2e_images: int = 2          # crops of each batch that go through the vectorizer (<= batch)
    draw_low: float = 0.2        # the drawing's hysteresis (score_held_apart's defaults)
    draw_high: float = 0.5
    draw_gap: float = 6.0
    min_length: float = 8.0      # traced strokes shorter than this (px) are dropped
    tolerance: float = 1.2       # fit (vectorize.FitParams)
    lam_count: float = 6.0
    radius: float = 1.0          # stroke radius (px), the scorer's pen width
    softness: float = 0.5
    refine_steps: int = 10
    refine_lr: float = 0.3
    lam_len: float = 1e-4
    lam_curv: float = 1e-2
    prune_below: float = 0.25
    band: int = 3                # e2e loss within this many px of the strokes
    save_every: int = 25

    def __post_init__(self):
        require_at_least(self, ("steps", "batch", "crop", "threads", "save_every"))
        require_at_least(self, ("crop",), 32)
        require_positive(self, ("lr", "sigma", "contrast", "face_min", "face_max", "radius", "softness", "refine_lr",
                                "tolerance"))
        require_positive(self, ("lr_min", "weight_decay", "w_dice", "e2e_weight", "direct_weight", "rotate",
                                "draw_gap", "min_length", "lam_count", "lam_len", "lam_curv", "prune_below"),
                         allow_zero=True)
        require_at_least(self, ("warmup", "refine_steps", "band"), 0)
        if not 0 <= int(self.e2e_images) <= int(self.batch):
            raise ValueError(f"e2e_images must be in [0, batch={self.batch}], got {self.e2e_images!r}")
        require_in_range(self, ("holdout_frac",), hi_open=True)
        if not 0 <= float(self.draw_low) < float(self.draw_high) <= 1:
            raise ValueError(f"need 0 <= draw_low < draw_high <= 1, got {self.draw_low!r}, {self.draw_high!r}")
        if self.face_min > self.face_max:
            raise ValueError(f"face_min must be <= face_max, got {self.face_min} > {self.face_max}")

    def roots(self) -> list[str]:
        return [r for r in (t.strip() for t in str(self.cufs).split(",")) if r]

    @property
    def uses_rasterizer(self) -> bool:
        return self.e2e_images > 0 and (self.e2e_weight > 0 or self.direct_weight > 0)


class FaceCrops:
    """Random crops of CUFS training pairs: (photo (H, W, 3), artist-line target, valid)."""

    def __init__(self, faces, cfg: E2ETrainConfig):
        if not faces:
            raise ValueError("no training face pairs")
        self.faces, self.cfg = faces, cfg

    def sample(self, rng: np.random.Generator):
        import cv2

        c, cfg = self.cfg.crop, self.cfg
        _, ph, sk = self.faces[int(rng.integers(len(self.faces)))]
        h, w = sk.shape
        face_w = 0.6 * w  # the CUFS faces fill about 60% of the width
        s = math.exp(rng.uniform(math.log(cfg.face_min / face_w), math.log(cfg.face_max / face_w)))
        nw, nh = max(8, round(w * s)), max(8, round(h * s))
        interp = cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR
        p = cv2.resize(ph, (nw, nh), interpolation=interp).astype(np.float32) / 255
        g = cv2.resize(sk, (nw, nh), interpolation=interp).astype(np.float32) / 255
        t = line_target(g, sigma=max(2.0, cfg.sigma * s), contrast=cfg.contrast)
        m = np.ones((nh, nw), np.float32)
        ang = float(rng.uniform(-cfg.rotate, cfg.rotate)) if cfg.rotate > 0 else 0.0
        if ang:
            rot = cv2.getRotationMatrix2D((nw / 2, nh / 2), ang, 1.0)
            p = cv2.warpAffine(p, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
            t = cv2.warpAffine(t, rot, (nw, nh), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            m = cv2.warpAffine(m, rot, (nw, nh), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT)
        # pad to the crop (photo reflected, no target there) and crop at random
        py, px = max(0, c - nh), max(0, c - nw)
        if py or px:
            pads = ((py // 2, py - py // 2), (px // 2, px - px // 2))
            p = np.pad(p, pads + ((0, 0),), mode="reflect")
            t, m = np.pad(t, pads), np.pad(m, pads)
        y0, x0 = int(rng.integers(t.shape[0] - c + 1)), int(rng.integers(t.shape[1] - c + 1))
        p, t, m = p[y0:y0 + c, x0:x0 + c], t[y0:y0 + c, x0:x0 + c], m[y0:y0 + c, x0:x0 + c]
        if rng.random() < 0.5:
            p, t, m = p[:, ::-1], t[:, ::-1], m[:, ::-1]
        return photo_jitter(np.ascontiguousarray(p), rng), np.ascontiguousarray(t), np.ascontiguousarray(m)

    def batch(self, n: int, rng: np.random.Generator):
        cols = list(zip(*(self.sample(rng) for _ in range(n))))
        x = torch.from_numpy(np.stack(cols[0])).permute(0, 3, 1, 2).contiguous()
        return x, torch.from_numpy(np.stack(cols[1]))[:, None], torch.from_numpy(np.stack(cols[2]))[:, None]


def draw_strokes(prob: np.ndarray, cfg: E2ETrainConfig):
    """The strokes of a line map as the project draws it: :func:`filters.draw_lines`'
    one-pixel centerlines (hysteresis ``draw_low``/``draw_high``, gaps linked, crumbs dropped),
    traced and fitted with quadratic Béziers (:mod:`vectorize`), radius ``cfg.radius``."""
    from filters import draw_lines
    from vectorize import FitParams, fit_paths, trace_paths

    keep = draw_lines(np.asarray(prob, np.float32), low=cfg.draw_low, high=cfg.draw_high, gap=cfg.draw_gap,
                      min_length=cfg.min_length, width=0.0)
    paths = trace_paths(keep, threshold=0.5, min_length=cfg.min_length)
    st = fit_paths(paths, FitParams(tolerance=cfg.tolerance, lam_count=cfg.lam_count))
    # a tiny closed loop fits as one curve that goes out and back (P0 == P2): its curvature
    # gradient blows up in refinement (NaN control points), and it draws a dot; drop it
    chord = np.linalg.norm(st.control[:, 2] - st.control[:, 0], axis=1)
    st = st.subset(np.flatnonzero(chord >= 1.0))
    st.radius = np.full_like(st.radius, cfg.radius)
    return st


def _raster(st, h, w, cfg):
    from vectorize import rasterize

    with torch.no_grad():
        return rasterize(torch.as_tensor(st.control), torch.as_tensor(st.radius), torch.as_tensor(st.opacity),
                         h, w, softness=cfg.softness)[0, 0]


def _sample_map(prob_map: torch.Tensor, pts: torch.Tensor) -> torch.Tensor:
    """Bilinear values (N,) of a (H, W) map at pixel coordinates (N, 2) (x, y; centres at +0.5)."""
    h, w = prob_map.shape
    gx = pts[:, 0] / w * 2 - 1
    gy = pts[:, 1] / h * 2 - 1
    grid = torch.stack([gx, gy], -1).view(1, 1, -1, 2).to(prob_map.dtype)
    return F.grid_sample(prob_map[None, None], grid, mode="bilinear", padding_mode="border",
                         align_corners=False).view(-1)


def e2e_terms(logit: torch.Tensor, target: torch.Tensor, valid: torch.Tensor, cfg: E2ETrainConfig) -> dict:
    """The end-to-end losses of the first ``cfg.e2e_images`` crops of a batch (see the module
    docstring): ``"e2e"`` (toward the rasterized refined strokes, near the strokes) and
    ``"direct"`` (the traced strokes with opacity from the map, L1 against the target), plus
    counts for the log. Crops whose map draws no stroke add nothing."""
    import cv2

    from vectorize import RefineParams, rasterize, refine

    k = min(int(cfg.e2e_images), logit.shape[0])
    h, w = logit.shape[-2:]
    prob = torch.sigmoid(logit.detach()).numpy()
    rp = RefineParams(steps=int(cfg.refine_steps), lr=cfg.refine_lr, lam_len=cfg.lam_len, lam_curv=cfg.lam_curv,
                      softness=cfg.softness, prune_below=cfg.prune_below, optimize_radius=False)
    kernel = np.ones((2 * cfg.band + 1, 2 * cfg.band + 1), np.uint8)
    e2e, direct, used, n0, n1, skipped = [], [], [], 0, 0, 0
    for i in range(k):
        st = draw_strokes(prob[i, 0], cfg)
        if len(st) == 0:
            continue
        n0 += len(st)
        tgt = target[i, 0].numpy()
        if cfg.direct_weight > 0:
            pm = torch.sigmoid(logit[i, 0])
            ctrl = torch.as_tensor(st.control)
            op = torch.stack([_sample_map(pm, ctrl[:, 0]), _sample_map(pm, ctrl[:, 2])], -1)
            img = rasterize(ctrl, torch.as_tensor(st.radius), op, h, w, softness=cfg.softness)[0, 0]
            v = valid[i, 0]
            direct.append(((img - target[i, 0]).abs() * v).sum() / v.sum().clamp(min=1.0))
        if cfg.e2e_weight > 0:
            try:
                ref = refine(st, tgt, rp)
            except ValueError:  # refinement diverged (non-finite strokes): no e2e target for this crop
                skipped += 1
                continue
            n1 += len(ref)
            r_img = _raster(ref, h, w, cfg) if len(ref) else torch.zeros(h, w)
            near = np.maximum(_raster(st, h, w, cfg).numpy(), r_img.numpy()) > 0.1
            near = cv2.dilate(near.astype(np.uint8), kernel) > 0
            e2e.append((r_img, torch.from_numpy(near.astype(np.float32)) * valid[i, 0]))
            used.append(i)
    out = {"strokes": float(n0), "refined": float(n1), "skipped": float(skipped)}
    zero = logit.sum() * 0
    if e2e:
        lg = logit[used]
        r = torch.stack([a for a, _ in e2e])[:, None]
        m = torch.stack([b for _, b in e2e])[:, None]
        out["e2e"] = soft_bce(lg, r, m) + cfg.w_dice * soft_dice(lg, r, m)
    else:
        out["e2e"] = zero
    out["direct"] = torch.stack(direct).mean() if direct else zero
    return out


def score_vector_held_apart(net, held: dict, cfg: E2ETrainConfig | None = None, *, scales=(1.0, 0.5)) -> dict:
    """Edge F of the *vector* drawing (the line map's strokes from :func:`draw_strokes`,
    rasterized by the soft SDF rasterizer at the pen radius) against the artist, per subset and
    size, as :func:`gan.edges.line_data.score_held_apart` does for the raster drawing."""
    cfg = cfg or E2ETrainConfig()

    def drawing(photo, s):
        prob = predict_heads(net, photo, want=("lines",))["lines"]
        c = dataclasses.replace(cfg, min_length=cfg.min_length * s)
        st = draw_strokes(prob, c)
        return 1.0 - (_raster(st, *prob.shape, c).numpy() if len(st) else np.zeros_like(prob))

    return held_apart_scores(held, drawing, scales=scales)


def _load_start(path):
    """(network, metadata) of an outline checkpoint that has a line head to fine-tune."""
    net, meta = load_edges(path, fold=False)
    if net.line_head is None:
        raise CheckpointError(f"{path}: this outline network has no line head to fine-tune "
                              "(train one: python -m gan.train_lines, then gan.export_lines)")
    return net, meta


def _e2e_step(enc, head, opt, data: FaceCrops, cfg: E2ETrainConfig, rng) -> dict:
    """One optimiser step of the line head: the line-target loss on the batch, plus the
    end-to-end terms through the rasterizer when they are on; the losses and stroke counts."""
    x, t, v = data.batch(cfg.batch, rng)
    with torch.no_grad():
        feats = enc.line_features(enc.stage_features(x))  # the line stages, if any, stay frozen here
    logit = head(x.mean(1, keepdim=True), feats)
    losses = line_loss(logit, t, v, cfg)
    if cfg.uses_rasterizer:
        terms = e2e_terms(logit, t, v, cfg)
        losses["loss"] = losses["loss"] + cfg.e2e_weight * terms["e2e"] + cfg.direct_weight * terms["direct"]
        losses.update(e2e=terms["e2e"].detach(), direct=terms["direct"].detach(),
                      strokes=terms["strokes"], refined=terms["refined"], skipped=terms["skipped"])
    opt.zero_grad(set_to_none=True)
    losses["loss"].backward()
    opt.step()
    return losses


def train_lines_e2e(cfg: E2ETrainConfig, *, progress: bool = True, faces=None) -> dict:
    """Fine-tune (or resume) the line head of ``cfg.edges`` end to end through the rasterizer;
    returns the last log record. ``faces`` ([(name, photo uint8 RGB, sketch uint8 grey)])
    replaces the CUFS training pairs on disk (the tests use tiny synthetic ones)."""
    torch.set_num_threads(max(1, cfg.threads))
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    net, meta = _load_start(cfg.edges)
    for p in net.parameters():
        p.requires_grad_(False)
    head = net.line_head
    for p in head.parameters():
        p.requires_grad_(True)
    enc = copy.deepcopy(net).fold()  # the frozen encoder, folded (same function, ~2x faster)
    enc.line_head = head
    opt = torch.optim.AdamW(head.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    step = 0
    last = out / "last.pt"
    if last.exists():
        blob = load_training_state(last, formats=(_FORMAT,), what="end-to-end line-head training")
        head.load_state_dict(blob["head"])
        opt.load_state_dict(blob["opt"])
        step = int(blob["step"])
        rng.bit_generator.state = blob["rng"]
        if progress:
            print(f"resumed from {last} at step {step}", flush=True)
    write_config(out / "config.json", cfg)
    if faces is None:
        faces = [p for tr, _ in cufs_faces(cfg).values() for p in tr]  # training pairs only
    data = FaceCrops(faces, cfg)
    if progress:
        print(f"{len(faces)} training face pairs; rasterizer {'on' if cfg.uses_rasterizer else 'off (control)'}",
              flush=True)
    enc.eval()
    head.train()
    meter, rec = StepMeter(), {}
    with JsonlLog(out / "log.jsonl", echo=progress) as log:
        while step < cfg.steps:
            for g in opt.param_groups:
                g["lr"] = lr_at(cfg, step)
            meter.add(_e2e_step(enc, head, opt, data, cfg, rng))
            step += 1
            if step % cfg.save_every == 0 or step == cfg.steps:
                rec = meter.record(step, round(lr_at(cfg, step - 1), 7))
                save_checkpoint(last, {"format": _FORMAT, "head": head.state_dict(), "opt": opt.state_dict(),
                                       "step": step, "rng": rng.bit_generator.state,
                                       "config": dataclasses.asdict(cfg)})
                log.write(rec)
                meter.reset()
    head.eval()
    if cfg.ship:
        extra = {k: v for k, v in meta.items() if k not in ("arch",)}
        extra["lines_e2e"] = {"config": dataclasses.asdict(cfg), "step": step}
        save_edges(cfg.ship, net, extra=extra)
    return rec


def export_lines_e2e(train_ckpt, out, *, edges: str | None = None) -> Path:
    """Write the start network (``edges``, default the one the run named) with the line head of
    a ``python -m gan.train_lines_e2e`` checkpoint to ``out`` (:func:`gan.save_edges`)."""
    blob = read_checkpoint(Path(train_ckpt), (_FORMAT,), "end-to-end line-head training")
    cfg = blob["config"]
    net, meta = _load_start(edges or cfg["edges"])
    net.line_head.load_state_dict(blob["head"])
    extra = {k: v for k, v in meta.items() if k not in ("arch",)}
    extra["lines_e2e"] = {"config": cfg, "step": int(blob["step"]), "from": str(train_ckpt)}
    return save_edges(out, net.eval(), extra=extra)


def main(argv=None) -> int:
    return run_main(E2ETrainConfig, train_lines_e2e, argv, prog="python -m gan.train_lines_e2e", description=__doc__.split("\n\n")[0],
                    required=("cufs", "edges", "out"))


if __name__ == "__main__":
    sys.exit(main())
