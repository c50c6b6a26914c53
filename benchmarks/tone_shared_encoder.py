"""Stage B v2 decision: should the tone head share the outline network's encoder?

    OMP_NUM_THREADS=1 python benchmarks/tone_shared_encoder.py --cufs path/to/cufs_student \
        --steps 1500 --out docs/bench/tone_shared_encoder.json

Trains a small U-Net decoder on the *frozen* stage features of the shipped outline network
(``gan/weights/edges.pt``: 20/40/80/80 channels at 1, 1/2, 1/4, 1/8 of the photo) plus the
photo's gray level, to the artist's tone on the CUFS training pairs (L1, AdamW, random
crops and flips, seeded), and scores it on the 18 held-apart pairs exactly as
``python -m evaluation.cufs`` does (SSIM and edge F of the drawing against the artist's),
beside the shipped v1 translator's tone head (a separate 0.49 M-parameter U-Net). If the
shared decoder reaches the v1 head's SSIM, one encoder could serve both heads; the script
prints both and the time per photo of each.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np


def build_decoder(ch=(20, 40, 80, 80), width: int = 24):
    import torch
    from torch import nn

    class ToneDecoder(nn.Module):
        """U-Net decoder over frozen encoder features: (photo, [f1..f4]) -> tone logit."""

        def __init__(self):
            super().__init__()

            def blk(cin, cout):
                return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.ReLU(inplace=True),
                                     nn.Conv2d(cout, cout, 3, padding=1), nn.ReLU(inplace=True))

            w = width
            self.d4 = blk(ch[3], 2 * w)
            self.d3 = blk(2 * w + ch[2], 2 * w)
            self.d2 = blk(2 * w + ch[1], w)
            self.d1 = blk(w + ch[0] + 1, w)
            self.out = nn.Conv2d(w, 1, 1)

        def forward(self, gray, feats):
            from torch.nn import functional as F

            f1, f2, f3, f4 = feats
            x = self.d4(f4)
            x = self.d3(torch.cat([F.interpolate(x, size=f3.shape[-2:], mode="bilinear", align_corners=False), f3], 1))
            x = self.d2(torch.cat([F.interpolate(x, size=f2.shape[-2:], mode="bilinear", align_corners=False), f2], 1))
            x = self.d1(torch.cat([F.interpolate(x, size=f1.shape[-2:], mode="bilinear", align_corners=False), f1, gray], 1))
            return self.out(x)

    return ToneDecoder()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cufs", required=True)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--crop", type=int, default=128)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--width", type=int, default=24)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    import torch
    from torch.nn import functional as F

    from evaluation.cufs import edge_f, load_pairs, ssim
    from evaluation._methods import learned_tone
    from gan import cufs_pairs, load_edges

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    enc, _ = load_edges(Path(__file__).resolve().parents[1] / "gan" / "weights" / "edges.pt", fold=True)
    enc.eval().requires_grad_(False)
    dec = build_decoder(width=a.width)
    n_par = sum(p.numel() for p in dec.parameters())
    train = cufs_pairs(a.cufs, "train")
    photos = [torch.from_numpy(np.ascontiguousarray(p.photo.transpose(2, 0, 1))) for p in train]
    tones = [torch.from_numpy(np.ascontiguousarray(1.0 - p.tone))[None] for p in train]  # paper = 1
    opt = torch.optim.AdamW(dec.parameters(), lr=a.lr, weight_decay=1e-4)

    def forward(x):
        with torch.no_grad():
            feats = enc.stage_features(x)
        gray = x.mean(1, keepdim=True)
        return dec(gray, feats)

    t0, hist = time.perf_counter(), []
    for step in range(a.steps):
        for g in opt.param_groups:
            g["lr"] = a.lr * 0.5 * (1 + np.cos(np.pi * step / a.steps))
        xs, ys = [], []
        for _ in range(a.batch):
            i = int(rng.integers(len(photos)))
            _, h, w = photos[i].shape
            y0, x0 = int(rng.integers(h - a.crop + 1)), int(rng.integers(w - a.crop + 1))
            x, y = photos[i][:, y0:y0 + a.crop, x0:x0 + a.crop], tones[i][:, y0:y0 + a.crop, x0:x0 + a.crop]
            if rng.random() < 0.5:
                x, y = x.flip(-1), y.flip(-1)
            xs.append(x)
            ys.append(y)
        x, y = torch.stack(xs), torch.stack(ys)
        loss = F.l1_loss(torch.sigmoid(forward(x)), y)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        hist.append(float(loss.detach()))
        if (step + 1) % 100 == 0:
            print(json.dumps({"step": step + 1, "l1": round(float(np.mean(hist[-100:])), 4),
                              "s": round(time.perf_counter() - t0, 1)}), flush=True)
    train_s = time.perf_counter() - t0
    dec.eval()
    held = load_pairs(a.cufs, "val")
    res = {}
    for name, fn in {
        "shared encoder + tone decoder": lambda im: torch.sigmoid(forward(
            torch.from_numpy(np.ascontiguousarray(im.transpose(2, 0, 1)))[None].float()))[0, 0].detach().numpy(),
        "v1 translator tone head (shipped)": learned_tone,
    }.items():
        s, f, t = [], [], []
        for _, photo, sk in held:
            t1 = time.perf_counter()
            with torch.no_grad():
                r = np.clip(fn(photo), 0, 1)
            t.append(time.perf_counter() - t1)
            s.append(ssim(r, sk))
            f.append(edge_f(r, sk))
        res[name] = {"ssim": round(float(np.mean(s)), 4), "edge_f": round(float(np.mean(f)), 4),
                     "s_per_photo": round(float(np.median(t)), 4), "n": len(s)}
        print(json.dumps({name: res[name]}), flush=True)
    rec = {"decoder_parameters": n_par, "steps": a.steps, "batch": a.batch, "crop": a.crop, "lr": a.lr,
           "seed": a.seed, "threads": a.threads, "train_seconds": round(train_s, 1),
           "final_train_l1": round(float(np.mean(hist[-100:])), 4), "held_apart": res}
    print(json.dumps(rec), flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(rec, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
