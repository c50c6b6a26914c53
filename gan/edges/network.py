"""The outline network (Stage B v2): :class:`PiDiNet`, pixel difference convolutions with
multi-scale side outputs, CPU-sized, and its U-Net decoder heads (:class:`ToneDecoder`).

The design follows PiDiNet (Su et al. 2021, https://arxiv.org/abs/2108.07009): a stem and four
stages of residual blocks whose 3x3 depthwise convolutions are pixel difference convolutions
(:mod:`gan.edges.pdc`); :meth:`PiDiNet.fold` replaces every PDC by an ``nn.Conv2d`` for
inference. Each stage ends in a side output (HED, Xie & Tu 2015,
https://arxiv.org/abs/1504.06375; RCF, Liu et al. 2017) through a small dilated context module
(CDCM) and a spatial attention (CSAM); a 1x1 convolution fuses the four upsampled side maps.
All outputs are logits of boundary probability.

Input: float32 (B, 3, H, W) RGB in [0, 1] (normalised inside). H, W any size >= 8.

The heads share the encoder: the pencil tone (``net.tone_head``, :meth:`PiDiNet.add_tone_head`,
trained on artist sketches with the encoder frozen by ``python -m gan.train_tone``, so the
outline is unchanged by it) and the artists' lines (``net.line_head``,
:meth:`PiDiNet.add_line_head`, ``python -m gan.train_lines``), each a :class:`ToneDecoder`.
:meth:`PiDiNet.heads` gives every map from one pass of the encoder. The choice was measured: on
the CUFS pairs held apart, the tone decoder reached a higher SSIM than the separate v1
translator's tone head (``benchmarks/tone_shared_encoder.py``, docs/results.md).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from .pdc import PDC_TYPES, PDCConv

__all__ = ["PiDiNet", "ToneDecoder", "count_parameters"]

# PiDiNet's "carv4" layout: per stage (cd, ad, rd, cv)
_LAYOUT = ["cd", "ad", "rd", "cv"] * 4
_MEAN = (0.4437, 0.4482, 0.3717)  # BSDS500 train, RGB
_STD = (0.2508, 0.2383, 0.2480)


class _Block(nn.Module):
    """PiDiNet block: depthwise PDC -> ReLU -> 1x1 conv, residual (strided: max-pool first)."""

    def __init__(self, cin: int, cout: int, kind: str, stride: int = 1, dense: bool = False):
        super().__init__()
        self.stride = stride
        self.pdc = PDCConv(cin, cin, kind, groups=1 if dense else cin)
        self.pw = nn.Conv2d(cin, cout, 1, bias=False)
        self.short = nn.Conv2d(cin, cout, 1) if (stride > 1 or cin != cout) else None

    def forward(self, x):
        if self.stride > 1:
            x = F.max_pool2d(x, 2, 2, ceil_mode=True)
        y = self.pw(F.relu(self.pdc(x), inplace=True))  # in place: the same numbers, less memory traffic
        return y.add_(self.short(x) if self.short is not None else x)


class _CDCM(nn.Module):
    """Compact dilation convolution module: 1x1 reduce, four dilated 3x3 (5, 7, 9, 11), summed."""

    def __init__(self, cin: int, cout: int):
        super().__init__()
        self.reduce = nn.Conv2d(cin, cout, 1)
        self.dil = nn.ModuleList([nn.Conv2d(cout, cout, 3, padding=d, dilation=d, bias=False)
                                  for d in (5, 7, 9, 11)])

    def forward(self, x):
        x = F.relu(self.reduce(x), inplace=True)
        out = self.dil[0](x)
        for d in self.dil[1:]:
            out = out.add_(d(x))
        return out


class _CSAM(nn.Module):
    """Compact spatial attention module: x * sigmoid(conv3x3(conv1x1(relu(x))))."""

    def __init__(self, c: int, mid: int = 4):
        super().__init__()
        self.c1 = nn.Conv2d(c, mid, 1)
        self.c2 = nn.Conv2d(mid, 1, 3, padding=1, bias=False)
        nn.init.constant_(self.c1.bias, 0.0)

    def forward(self, x):
        return x * torch.sigmoid(self.c2(self.c1(F.relu(x))))


class ToneDecoder(nn.Module):
    """U-Net decoder of the pencil tone over a :class:`PiDiNet`'s stage features.

    ``forward(gray (B, 1, H, W), [f1, f2, f3, f4])`` -> tone logit (B, 1, H, W) (sigmoid: ink
    of the tone in [0, 1], paper = 0). Each stage upsamples (bilinear), concatenates the skip
    features and runs two 3x3 convolutions with ReLU; the last one also sees the gray photo.

    Args:
        channels: the encoder's stage channels (``PiDiNet``: w, 2w, 4w, 4w).
        width: channels of the two finest decoder stages (the coarser ones have twice as many).
    """

    def __init__(self, channels=(20, 40, 80, 80), width: int = 24):
        super().__init__()
        if len(channels) != 4 or width < 1:
            raise ValueError(f"need 4 stage channels and width >= 1, got {channels!r}, {width!r}")

        def blk(cin, cout):
            return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.ReLU(inplace=True),
                                 nn.Conv2d(cout, cout, 3, padding=1), nn.ReLU(inplace=True))

        c1, c2, c3, c4 = (int(c) for c in channels)
        self.channels, self.width = (c1, c2, c3, c4), int(width)
        w = self.width
        self.d4 = blk(c4, 2 * w)
        self.d3 = blk(2 * w + c3, 2 * w)
        self.d2 = blk(2 * w + c2, w)
        self.d1 = blk(w + c1 + 1, w)
        self.out = nn.Conv2d(w, 1, 1)

    def forward(self, gray: torch.Tensor, feats) -> torch.Tensor:
        f1, f2, f3, f4 = feats

        def up(x, f):  # by exactly 2, then cropped: each coarse pixel stays on the 2 x 2 it pooled
            x = F.interpolate(x, scale_factor=2.0, mode="bilinear", align_corners=False)
            return x[..., : f.shape[-2], : f.shape[-1]]

        x = self.d4(f4)
        x = self.d3(torch.cat([up(x, f3), f3], 1))
        x = self.d2(torch.cat([up(x, f2), f2], 1))
        x = self.d1(torch.cat([up(x, f1), f1, gray], 1))
        return self.out(x)


class PiDiNet(nn.Module):
    """Pixel difference network: (B, 3, H, W) photo in [0, 1] -> list of ``stages`` + 1 logit
    maps (B, 1, H, W): one side output per stage (fine to coarse) and the fused map (last).

    Args:
        width: channels of the first stage (PiDiNet-Tiny 20, -Small 30, full 60); stages have
            width, 2*width, 4*width, 4*width channels.
        dil: channels of each side's context module (0: no CDCM/CSAM, a plain 1x1 side).
        context_from: the first stage (0-based) with a context module; the stages before it
            have a plain 1x1 side over their own channels (0: every stage, PiDiNet's design).
            The first stage's module runs at full resolution and costs about as much as the
            rest of the network on ONNX Runtime (``benchmarks/bench_edge_archs.py``).
        layout: 16 PDC kinds, four blocks per stage (default PiDiNet's "carv4").
        conv: ``"depthwise"`` PDCs (PiDiNet, fewest parameters) or ``"dense"`` PDCs (more
            parameters, but several times faster to train on a CPU: depthwise backward passes
            are slow there).
        stages: 4 (PiDiNet: strides 1, 2, 4, 8) or 5 (HED's depth: a fifth stage at stride 16
            with 4*width channels and the fourth stage's PDC kinds, for more context at one
            scale; its side output joins the fusion).

    Example:
        >>> net = PiDiNet(width=8)
        >>> outs = net(torch.rand(1, 3, 40, 56))
        >>> len(outs), tuple(outs[-1].shape)
        (5, (1, 1, 40, 56))
    """

    def __init__(self, width: int = 20, dil: int = 8, layout: list[str] | None = None,
                 conv: str = "depthwise", stages: int = 4, context_from: int = 0):
        super().__init__()
        layout = list(layout or _LAYOUT)
        if len(layout) != 16 or any(k not in PDC_TYPES for k in layout):
            raise ValueError(f"layout must be 16 kinds from {PDC_TYPES}, got {layout!r}")
        if width < 1 or dil < 0:
            raise ValueError(f"width must be >= 1 and dil >= 0, got width={width}, dil={dil}")
        if conv not in ("depthwise", "dense"):
            raise ValueError(f"conv must be 'depthwise' or 'dense', got {conv!r}")
        if stages not in (4, 5):
            raise ValueError(f"stages must be 4 or 5, got {stages!r}")
        if not 0 <= context_from < stages:
            raise ValueError(f"context_from must be a stage, 0 to {stages - 1}, got {context_from!r}")
        self.width, self.dil, self.layout, self.conv, self.stages = width, dil, layout, conv, int(stages)
        self.context_from = int(context_from) if dil > 0 else 0
        self.register_buffer("mean", torch.tensor(_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(_STD).view(1, 3, 1, 1), persistent=False)
        ch = [width, 2 * width, 4 * width, 4 * width, 4 * width][: self.stages]
        self.stem = PDCConv(3, width, layout[0])
        blocks = []
        cin = width
        for s in range(self.stages):
            for j in range(4):
                if s == 0 and j == 0:
                    continue  # the stem is the first "block" of stage 1
                stride = 2 if (j == 0 and s > 0) else 1
                blocks.append(_Block(cin, ch[s], layout[4 * min(s, 3) + j], stride, dense=conv == "dense"))
                cin = ch[s]
        self.blocks = nn.ModuleList(blocks)
        if dil > 0:
            k = self.context_from
            self.ctx = nn.ModuleList([nn.Sequential(_CDCM(c, dil), _CSAM(dil)) if i >= k else nn.Identity()
                                      for i, c in enumerate(ch)])
            side_in = [dil if i >= k else c for i, c in enumerate(ch)]
        else:
            self.ctx = None
            side_in = ch
        self.side = nn.ModuleList([nn.Conv2d(c, 1, 1) for c in side_in])
        self.fuse = nn.Conv2d(self.stages, 1, 1)
        nn.init.constant_(self.fuse.weight, 1.0 / self.stages)
        nn.init.constant_(self.fuse.bias, 0.0)
        self.tone_head: ToneDecoder | None = None
        self.line_head: ToneDecoder | None = None
        #: the line head's own copies of the encoder's last stages (``add_line_stages``), or None
        self.line_stages: nn.ModuleList | None = None

    def add_line_head(self, width: int = 24) -> ToneDecoder:
        """Attach a new line head over this network's stage features (returns it): a
        :class:`ToneDecoder`-shaped U-Net decoder whose sigmoid is the probability that an
        artist draws a line there (trained on artists' sketches by ``python -m gan.train_lines``;
        the boundary head beside it keeps BSDS500's object outlines)."""
        w = self.width
        self.line_head = ToneDecoder((w, 2 * w, 4 * w, 4 * w), width)
        return self.line_head

    def add_line_stages(self, n: int = 2) -> nn.ModuleList:
        """Give the line head its own copy of the encoder's last ``n`` of stages 3-4 (1 or 2;
        returns the copied blocks): ``python -m gan.train_lines --line-stages N`` fine-tunes
        them with the head on artists' sketches while the boundary and tone heads keep the
        shared encoder unchanged. Fresh copies compute exactly what the shared stages do."""
        import copy

        n = int(n)
        if n not in (1, 2):
            raise ValueError(f"line stages must be 1 or 2, got {n!r}")
        first = 4 * (4 - n) - 1  # stage s (1-based, s >= 2) is blocks [4(s-1)-1, 4s-1)
        self.line_stages = nn.ModuleList(copy.deepcopy(b) for b in self.blocks[first:15])
        return self.line_stages

    def line_features(self, feats) -> list[torch.Tensor]:
        """The four stage features the line head reads: the shared ones, the last stages
        recomputed by the line head's own copies where it has them (:meth:`add_line_stages`)."""
        if self.line_stages is None:
            return list(feats[:4])
        n = len(self.line_stages) // 4
        x, out = feats[3 - n], list(feats[: 4 - n])
        for i, blk in enumerate(self.line_stages):
            x = blk(x)
            if i % 4 == 3:
                out.append(x)
        return out

    def heads(self, x: torch.Tensor, want=("boundary", "lines", "tone")) -> dict:
        """Logits (B, 1, H, W) of the heads in ``want`` from one pass of the encoder:
        ``"boundary"`` (the fused outline map), and ``"lines"`` / ``"tone"`` where the network
        has those heads (a head it lacks is left out)."""
        if x.ndim != 4 or x.shape[1] != 3:
            raise ValueError(f"expected input (B, 3, H, W), got {tuple(x.shape)}")
        shared_only_for_lines = self.line_stages is not None and not ({"boundary", "tone"} & set(want))
        upto = 4 - len(self.line_stages) // 4 if shared_only_for_lines else None
        feats = self.stage_features(x, upto)
        gray = x.mean(1, keepdim=True)
        out = {}
        if "boundary" in want:
            out["boundary"] = self._outline(feats, x.shape[-2:])[-1]
        if "lines" in want and self.line_head is not None:
            out["lines"] = self.line_head(gray, self.line_features(feats))
        if "tone" in want and self.tone_head is not None:
            out["tone"] = self.tone_head(gray, feats[:4])
        return out

    def add_tone_head(self, width: int = 24) -> ToneDecoder:
        """Attach a new :class:`ToneDecoder` over this network's stage features (returns it)."""
        w = self.width
        self.tone_head = ToneDecoder((w, 2 * w, 4 * w, 4 * w), width)
        return self.tone_head

    def sketch(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(fused boundary logit, tone logit), each (B, 1, H, W), from one pass of the encoder;
        needs a tone head (:meth:`add_tone_head`, or a checkpoint that has one)."""
        if self.tone_head is None:
            raise ValueError("this outline network has no tone head (train one: python -m gan.train_tone)")
        if x.ndim != 4 or x.shape[1] != 3:
            raise ValueError(f"expected input (B, 3, H, W), got {tuple(x.shape)}")
        feats = self.stage_features(x)
        return self._outline(feats, x.shape[-2:])[-1], self.tone_head(x.mean(1, keepdim=True), feats[:4])

    def stage_features(self, x: torch.Tensor, upto: int | None = None) -> list[torch.Tensor]:
        """The features at the end of each stage (the first ``upto`` stages only, if given)."""
        x = (x - self.mean) / self.std
        x = self.stem(x)
        feats = []
        for i, blk in enumerate(self.blocks):
            x = blk(x)
            if i % 4 == 2:  # last block of each stage (2, 6, 10, 14, 18)
                feats.append(x)
                if upto is not None and len(feats) >= upto:
                    break
        return feats

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        if x.ndim != 4 or x.shape[1] != 3:
            raise ValueError(f"expected input (B, 3, H, W), got {tuple(x.shape)}")
        return self._outline(self.stage_features(x), x.shape[-2:])

    def _outline(self, feats, size) -> list[torch.Tensor]:
        h, w = size
        outs = []
        for i, f in enumerate(feats):
            if self.ctx is not None:
                f = self.ctx[i](f)
            s = self.side[i](f)
            if s.shape[-2:] != (h, w):
                # stage i's pixel k pools input pixels [k * 2^i, (k + 1) * 2^i) (ceil-mode max-pools):
                # upsample by exactly 2^i and crop, so that a side output stays on its pixels when
                # H or W is not a multiple of 2^i (resizing straight to (H, W) stretched it by up to
                # 2^i - 1 px across the image, e.g. 7 px at the far edge of a 481 x 321 photo)
                s = F.interpolate(s, scale_factor=float(2 ** i), mode="bilinear", align_corners=False)
                s = s[..., :h, :w]
            outs.append(s)
        outs.append(self.fuse(torch.cat(outs, 1)))
        return outs

    @torch.no_grad()
    def fold(self) -> "PiDiNet":
        """Replace every PDC by the equivalent plain ``nn.Conv2d`` (in place; returns self)."""
        for mod in list(self.modules()):
            for name, child in list(mod.named_children()):
                if isinstance(child, PDCConv):
                    setattr(mod, name, child.folded().to(child.weight.device))
        return self


def count_parameters(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())
