"""Soft SDF rasterizer: forward + backward time, culled (tiles) vs dense reference.

    python benchmarks/bench_raster.py [--repeats 3] [--threads 1]

Cases: 300 strokes on 128x128 and 1000 strokes on 512x512 (random short strokes, radius
0.5-3.5 px), ink and paint modes. The dense reference evaluates every stroke at every pixel;
at 512x512 it is computed in chunks of strokes with recomputation (ink mode) so it fits in
memory. Ratios are dense / culled, measured in one run.
"""

from __future__ import annotations

import argparse
import time

import torch

from vectorize import rasterize, rasterize_dense


def strokes(n, size, seed=0):
    g = torch.Generator().manual_seed(seed)
    c = torch.rand(n, 3, 2, generator=g) * size
    c[:, 1:] = c[:, :1] + (c[:, 1:] - c[:, :1]) * (24.0 / size)  # strokes ~ up to 24 px long
    r = torch.rand(n, 2, generator=g) * 3 + 0.5
    o = torch.rand(n, 2, generator=g) * 0.8 + 0.2
    col = torch.rand(n, 3, generator=g)
    return c, r, o, col


def dense_ink_chunked(c, r, o, h, w, target, chunk=50):
    """Dense ink forward + backward in stroke chunks: total log-transmittance first (the sum
    over chunks of log(1 - ink of the chunk)), then per-chunk recomputation with autograd
    (exact gradient of the same loss)."""
    def log_transmittance(i):
        ink = rasterize_dense(c[i:i + chunk], r[i:i + chunk], o[i:i + chunk], h, w).reshape(-1)
        return torch.log1p(-ink.clamp(max=1 - 1e-6))

    with torch.no_grad():
        total = torch.zeros(h * w)
        for i in range(0, len(c), chunk):
            total += log_transmittance(i)
    tot = total.clone().requires_grad_(True)
    loss = ((1 - torch.exp(tot)) - target.reshape(-1)).abs().mean()
    loss.backward()
    g = tot.grad
    for i in range(0, len(c), chunk):
        log_transmittance(i).backward(g)
    return loss


def fwd_bwd(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    print(f"# rasterizer forward+backward (CPU, {a.threads} thread(s), median of {a.repeats})\n")
    print("| case | mode | culled ms | dense ms | dense / culled |")
    print("|---|---|---|---|---|")
    for n, size in ((300, 128), (1000, 512)):
        c, r, o, col = strokes(n, size)
        target = torch.rand(size, size, generator=torch.Generator().manual_seed(1))
        for mode in ("ink", "paint"):
            def culled():
                cc = c.clone().requires_grad_(True)
                out = rasterize(cc, r, o, size, size, color=col, mode=mode)
                tgt = target if mode == "ink" else target.expand(3, -1, -1)
                (out - tgt).abs().mean().backward()

            def dense():
                cc = c.clone().requires_grad_(True)
                if size > 256:
                    if mode == "paint":
                        return None
                    return dense_ink_chunked(cc, r, o, size, size, target)
                out = rasterize_dense(cc, r, o, size, size, color=col, mode=mode)
                tgt = target if mode == "ink" else target.expand(3, -1, -1)
                (out - tgt).abs().mean().backward()

            tc = sorted(fwd_bwd(culled) for _ in range(a.repeats))[a.repeats // 2]
            if size > 256 and mode == "paint":
                print(f"| {n} strokes, {size}x{size} | {mode} | {tc * 1e3:.0f} | n/a (dense paint needs "
                      f"{n}x{size}x{size} coverage in memory) | - |")
                continue
            reps = 1 if size > 256 else a.repeats
            td = sorted(fwd_bwd(dense) for _ in range(reps))[reps // 2]
            print(f"| {n} strokes, {size}x{size} | {mode} | {tc * 1e3:.0f} | {td * 1e3:.0f} | {td / tc:.1f} |")


if __name__ == "__main__":
    main()
