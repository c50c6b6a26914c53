"""Stage B v2 outline network: pixel difference convolutions, multi-scale side outputs, CPU-sized.

The design follows PiDiNet (Su et al. 2021, "Pixel Difference Networks for Efficient Edge
Detection", https://arxiv.org/abs/2108.07009): a stem and four stages of residual blocks whose
3x3 depthwise convolutions are *pixel difference convolutions* (PDC) — classical gradient
operators with learnable weights:

* ``"cv"``: a plain 3x3 convolution;
* ``"cd"`` (central difference): ``y = sum_i w_i (x_i - x_c)``;
* ``"ad"`` (angular difference): ``y = sum_i w_i (x_i - x_{i'})``, i' the clockwise neighbour;
* ``"rd"`` (radial difference): 5x5 support, ``y = sum_i w_i (x_{outer i} - x_{inner i})``.

Each PDC is linear in its weights, so it *folds* into a plain convolution (:func:`pdc_kernel`);
training runs the folded kernel too, and :meth:`PiDiNet.fold` replaces every PDC by an
``nn.Conv2d`` for inference (tested equal to the explicit differences). Each stage ends in a
side output (HED, Xie & Tu 2015, https://arxiv.org/abs/1504.06375; RCF, Liu et al. 2017)
through a small dilated context module (CDCM) and a spatial attention (CSAM); a 1x1 convolution
fuses the four upsampled side maps. All outputs are logits of boundary probability.

Input: float32 (B, 3, H, W) RGB in [0, 1] (normalised inside). H, W any size >= 8.

The pencil tone shares the encoder: :class:`ToneDecoder`, a small U-Net decoder over the four
stage features (and the photo's gray level), attached as ``net.tone_head``
(:meth:`PiDiNet.add_tone_head`) and trained on artist sketches with the encoder frozen
(``python -m gan.train_tone``), so the outline is unchanged by it. :meth:`PiDiNet.sketch` gives
both maps from one pass of the encoder. The choice was measured: on the CUFS pairs held apart,
this decoder reached a higher SSIM than the separate v1 translator's tone head
(``benchmarks/tone_shared_encoder.py``, docs/results.md).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

__all__ = ["PDC_TYPES", "pdc_kernel", "PDCConv", "PiDiNet", "ToneDecoder", "pdc_explicit", "save_edges",
           "load_edges", "predict_edges", "predict_sketch", "EdgeDetector", "cached_edge_detector",
           "DEFAULT_EDGES", "grow_pidinet"]

PDC_TYPES = ("cv", "cd", "ad", "rd")
# clockwise neighbour of each of the 9 positions of a flattened 3x3 window (PiDiNet's "ad")
_AD_PERM = [3, 0, 1, 6, 4, 2, 7, 8, 5]
_AD_INV = [1, 2, 5, 0, 4, 8, 3, 6, 7]  # its inverse: the clockwise neighbour of position i
# PiDiNet's "carv4" layout: per stage (cd, ad, rd, cv)
_LAYOUT = ["cd", "ad", "rd", "cv"] * 4
_MEAN = (0.4437, 0.4482, 0.3717)  # BSDS500 train, RGB
_STD = (0.2508, 0.2383, 0.2480)


def pdc_kernel(weight: torch.Tensor, kind: str) -> tuple[torch.Tensor, int]:
    """Fold a PDC's (Cout, Cin/g, 3, 3) weight into a plain kernel; returns (kernel, padding)."""
    if kind == "cv":
        return weight, 1
    if kind == "cd":
        k = weight.clone()
        k[:, :, 1, 1] = k[:, :, 1, 1] - weight.sum(dim=(2, 3))
        return k, 1
    if kind == "ad":
        s = weight.shape
        w = weight.reshape(s[0], s[1], 9)
        return (w - w[:, :, _AD_PERM]).reshape(s), 1
    if kind == "rd":
        s = weight.shape
        w = weight.reshape(s[0], s[1], 9)
        buf = w.new_zeros(s[0], s[1], 25)
        buf[:, :, [0, 2, 4, 10, 14, 20, 22, 24]] = w[:, :, 1:]
        buf[:, :, [6, 7, 8, 11, 13, 16, 17, 18]] = -w[:, :, 1:]
        return buf.reshape(s[0], s[1], 5, 5), 2
    raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")


def pdc_explicit(x: torch.Tensor, weight: torch.Tensor, kind: str, groups: int = 1) -> torch.Tensor:
    """The pixel differences computed literally (unfolded windows), for tests: slow, exact."""
    b, c, h, w = x.shape
    if kind == "rd":
        win = F.unfold(x, 5, padding=2).reshape(b, c, 25, h, w)
        outer = win[:, :, [0, 2, 4, 10, 14, 20, 22, 24]]
        inner = win[:, :, [6, 7, 8, 11, 13, 16, 17, 18]]
        diff = outer - inner  # (B, C, 8, H, W) against weights 1..8
        wts = weight.reshape(weight.shape[0], weight.shape[1], 9)[:, :, 1:]
    else:
        win = F.unfold(x, 3, padding=1).reshape(b, c, 9, h, w)
        if kind == "cv":
            diff = win
        elif kind == "cd":
            diff = win - win[:, :, 4:5]
        elif kind == "ad":
            diff = win - win[:, :, _AD_INV]
        else:
            raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")
        wts = weight.reshape(weight.shape[0], weight.shape[1], 9)
    cout, cin_g = wts.shape[:2]
    out = []
    for g in range(groups):
        d = diff[:, g * cin_g:(g + 1) * cin_g]  # (B, cin_g, K, H, W)
        wg = wts[g * (cout // groups):(g + 1) * (cout // groups)]  # (cout_g, cin_g, K)
        out.append(torch.einsum("bckhw,ock->bohw", d, wg))
    return torch.cat(out, 1)


class PDCConv(nn.Module):
    """A 3x3 pixel difference convolution (``kind`` in :data:`PDC_TYPES`), run folded."""

    def __init__(self, cin: int, cout: int, kind: str, groups: int = 1):
        super().__init__()
        if kind not in PDC_TYPES:
            raise ValueError(f"kind must be one of {PDC_TYPES}, got {kind!r}")
        self.kind, self.groups = kind, groups
        self.weight = nn.Parameter(torch.empty(cout, cin // groups, 3, 3))
        nn.init.kaiming_normal_(self.weight, nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        k, pad = pdc_kernel(self.weight, self.kind)
        return F.conv2d(x, k, padding=pad, groups=self.groups)

    def folded(self) -> nn.Conv2d:
        k, pad = pdc_kernel(self.weight.detach(), self.kind)
        conv = nn.Conv2d(self.weight.shape[1] * self.groups, self.weight.shape[0], k.shape[-1],
                         padding=pad, groups=self.groups, bias=False)
        conv.weight.data.copy_(k)
        return conv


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
        y = self.pw(F.relu(self.pdc(x)))
        return y + (self.short(x) if self.short is not None else x)


class _CDCM(nn.Module):
    """Compact dilation convolution module: 1x1 reduce, four dilated 3x3 (5, 7, 9, 11), summed."""

    def __init__(self, cin: int, cout: int):
        super().__init__()
        self.reduce = nn.Conv2d(cin, cout, 1)
        self.dil = nn.ModuleList([nn.Conv2d(cout, cout, 3, padding=d, dilation=d, bias=False)
                                  for d in (5, 7, 9, 11)])

    def forward(self, x):
        x = F.relu(self.reduce(x))
        return sum(d(x) for d in self.dil)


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
                 conv: str = "depthwise", stages: int = 4):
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
        self.width, self.dil, self.layout, self.conv, self.stages = width, dil, layout, conv, int(stages)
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
            self.ctx = nn.ModuleList([nn.Sequential(_CDCM(c, dil), _CSAM(dil)) for c in ch])
            side_in = [dil] * self.stages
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


@torch.no_grad()
def grow_pidinet(net: PiDiNet, *, width: int | None = None, conv: str | None = None,
                 noise: float = 0.0, seed: int = 0, stages: int | None = None) -> PiDiNet:
    """A larger :class:`PiDiNet` that computes the same function as ``net`` (Net2Net-style
    growth, Chen et al. 2016, https://arxiv.org/abs/1511.05641), to go on training a converged
    small network with more capacity instead of starting again.

    * ``width`` > ``net.width``: every stage gets proportionally more channels; each new channel
      copies a randomly chosen old one (seeded), and the layers that read a copied channel
      divide its weights by the number of copies, so sums are unchanged.
    * ``conv="dense"`` from ``"depthwise"``: each depthwise PDC becomes a full PDC whose
      off-diagonal filters are zero (the same function; training then fills them in).

    * ``stages=5`` from 4: a fifth stage (stride 16, newly initialised) whose side output gets
      fusion weight 0, so the fused map is unchanged until training uses it (the new side
      output is supervised from the first step).

    The context modules, side outputs and fusion keep their sizes. ``noise`` > 0 adds Gaussian
    noise of that fraction of each grown layer's weight std (breaks the symmetry of copied
    channels; 0 keeps the function exactly). The tone head is not carried over: it reads the
    encoder's features, so train a new one on the grown encoder (``python -m gan.train_tone``).

    Example:
        >>> small = PiDiNet(width=4, dil=4).eval()
        >>> big = grow_pidinet(small, width=6, conv="dense").eval()
        >>> x = torch.rand(1, 3, 24, 24)
        >>> bool(torch.allclose(small(x)[-1], big(x)[-1], atol=1e-5))
        True
    """
    from ._grow import add_noise, channel_maps

    width = net.width if width is None else int(width)
    conv = net.conv if conv is None else conv
    stages = net.stages if stages is None else int(stages)
    if width < net.width:
        raise ValueError(f"width can only grow: {net.width} -> {width}")
    if stages < net.stages:
        raise ValueError(f"stages can only grow: {net.stages} -> {stages}")
    if stages > net.stages and width != net.width:
        raise ValueError("grow the width and the stages in two calls (a new stage reads the old width)")
    if net.conv == "dense" and conv == "depthwise":
        raise ValueError("a dense network cannot become depthwise without changing its function")
    if stages > net.stages:  # a new stage: the old modules copied, the new side's fusion weight 0
        with torch.random.fork_rng(devices=[]):  # the new stage's default initialisation, seeded
            torch.manual_seed(int(seed))
            new = PiDiNet(width, net.dil, layout=net.layout, conv=net.conv, stages=stages)
        state = new.state_dict()
        for k, v in net.state_dict().items():
            if k.startswith("tone_head."):
                continue  # not carried over (see above)
            if k == "fuse.weight":
                state[k] = torch.cat([v, torch.zeros(1, stages - net.stages, 1, 1)], 1)
            else:
                state[k] = v
        new.load_state_dict(state)
        return new if conv == net.conv else grow_pidinet(new, conv=conv, noise=noise, seed=seed)
    new = PiDiNet(width, net.dil, layout=net.layout, conv=conv, stages=net.stages)
    gen = torch.Generator().manual_seed(int(seed))
    maps, counts = channel_maps(net.width, width, (1, 2, 4, 4, 4)[: net.stages], gen)

    def read(w, s):  # weights (out, in, ...) reading stage s's channels: widen the input dim
        return w[:, maps[s]] / counts[s][maps[s]].view(1, -1, *([1] * (w.ndim - 2)))

    def noisy(w):
        return add_noise(w, noise, gen)

    new.stem.weight.copy_(noisy(net.stem.weight[maps[0]]))
    stage_in = 0
    for i, (old_b, new_b) in enumerate(zip(net.blocks, new.blocks)):
        stage_out = (i + 1) // 4  # blocks 0-2: stage 0, 3-6: stage 1, ...
        g_in = maps[stage_in]
        w = old_b.pdc.weight
        if old_b.pdc.groups == 1:  # dense -> dense
            w = read(w[g_in], stage_in)
        elif conv == "dense":  # depthwise -> dense: the depthwise filters on the diagonal
            same = (g_in.view(-1, 1) == g_in.view(1, -1)).float().view(len(g_in), len(g_in), 1, 1)
            w = same * (w[g_in, 0] / counts[stage_in][g_in].view(-1, 1, 1)).unsqueeze(1)
        else:  # depthwise -> depthwise
            w = w[g_in]
        new_b.pdc.weight.copy_(noisy(w))
        new_b.pw.weight.copy_(noisy(read(old_b.pw.weight[maps[stage_out]], stage_in)))
        if old_b.short is not None:
            new_b.short.weight.copy_(noisy(read(old_b.short.weight[maps[stage_out]], stage_in)))
            new_b.short.bias.copy_(old_b.short.bias[maps[stage_out]])
        stage_in = stage_out
    if net.ctx is not None:
        for s in range(net.stages):
            new.ctx[s].load_state_dict({k: v for k, v in net.ctx[s].state_dict().items()
                                        if not k.startswith("0.reduce.weight")}, strict=False)
            new.ctx[s][0].reduce.weight.copy_(read(net.ctx[s][0].reduce.weight, s))
        new.side.load_state_dict(net.side.state_dict())
    else:
        for s in range(net.stages):
            new.side[s].weight.copy_(read(net.side[s].weight, s))
            new.side[s].bias.copy_(net.side[s].bias)
    new.fuse.load_state_dict(net.fuse.state_dict())
    return new


def count_parameters(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())


_FORMAT = "sketchify-edges"


def save_edges(path, net: PiDiNet, *, extra: dict | None = None) -> "Path":
    """Write an inference checkpoint of the outline network (atomically): weights (unfolded,
    so training can go on from it), its tone head if it has one, architecture and ``extra``
    (command, data, val numbers)."""
    import json
    from pathlib import Path

    from sketchcore import atomic_write

    p = Path(path)
    arch = {"width": net.width, "dil": net.dil, "layout": net.layout, "conv": net.conv}
    if net.stages != 4:
        arch["stages"] = net.stages
    if net.tone_head is not None:
        arch["tone_width"] = net.tone_head.width
    if net.line_head is not None:
        arch["line_width"] = net.line_head.width
    if net.line_stages is not None:
        arch["line_stages"] = len(net.line_stages) // 4
    blob = {"format": _FORMAT, "version": 1, "arch": arch,
            "model": {k: v.cpu() for k, v in net.state_dict().items()},
            "extra": json.loads(json.dumps(extra or {}, default=str))}
    atomic_write(p, lambda f: torch.save(blob, f))
    return p


def load_edges(path, *, fold: bool = True) -> tuple[PiDiNet, dict]:
    """(network in eval mode, metadata) from :func:`save_edges` or a training checkpoint of
    ``python -m gan.train_edges``. ``fold`` turns every PDC into a plain convolution.
    Raises :class:`gan.CheckpointError` naming the file and the reason."""
    from pathlib import Path

    from ._model import CheckpointError, read_checkpoint

    p = Path(path)
    blob = read_checkpoint(p, (_FORMAT, "sketchify-edges-train"), "outline-network")
    try:
        if blob["format"] == _FORMAT:
            arch = blob["arch"]
        else:
            c = blob["config"]
            arch = {"width": c["width"], "dil": c["dil"], "conv": c.get("conv", "depthwise"),
                    "stages": c.get("stages", 4)}
        net = PiDiNet(arch["width"], arch["dil"], layout=arch.get("layout"), conv=arch.get("conv", "depthwise"),
                      stages=int(arch.get("stages", 4)))
        if arch.get("tone_width"):
            net.add_tone_head(int(arch["tone_width"]))
        if arch.get("line_width"):
            net.add_line_head(int(arch["line_width"]))
        if arch.get("line_stages"):
            net.add_line_stages(int(arch["line_stages"]))
        net.load_state_dict(blob["model"])
    except (KeyError, RuntimeError, TypeError, ValueError) as e:
        raise CheckpointError(f"{p}: checkpoint does not match the outline network ({e})") from e
    net.eval()
    if fold:
        net.fold()
    return net, {"arch": arch, **blob.get("extra", {}), "step": blob.get("step")}


#: the outline network shipped with the package (see gan/weights/MODEL_CARD_edges.md)
DEFAULT_EDGES = __import__("pathlib").Path(__file__).resolve().parent / "weights" / "edges.pt"


@torch.no_grad()
def predict_edges(net: PiDiNet, image, scales=(1.0,)):
    """Fused boundary probability (H, W) float32 of a float32 RGB [0, 1] photo (H, W, 3);
    several ``scales`` (e.g. ``(0.5, 1, 1.5)``) are run and averaged (multi-scale inference)."""
    import cv2
    import numpy as np

    h, w = image.shape[:2]
    acc = np.zeros((h, w), np.float32)
    for s in scales:
        if not (0.1 <= float(s) <= 4):
            raise ValueError(f"scales must be in [0.1, 4], got {s!r}")
        size = (max(8, round(w * s)), max(8, round(h * s)))
        im = image if s == 1 else cv2.resize(image, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
        p = torch.sigmoid(net(_as_input(im))[-1])[0, 0].contiguous().numpy()
        acc += p if s == 1 else cv2.resize(p, (w, h), interpolation=cv2.INTER_LINEAR)
    return acc / len(scales)


def _as_input(im):
    import numpy as np

    # channels-last: ~1.7x faster depthwise convolutions on a CPU (same numbers)
    x = torch.from_numpy(np.ascontiguousarray(im, dtype=np.float32)).permute(2, 0, 1)[None]
    return x.contiguous(memory_format=torch.channels_last)


@torch.no_grad()
def predict_sketch(net: PiDiNet, image, scales=(1.0,)):
    """(boundary probability, tone ink) (H, W) float32 of a float32 RGB [0, 1] photo: the tone
    from the network's tone head at scale 1, sharing that pass of the encoder with the outline;
    other ``scales`` add outline maps to the average (as :func:`predict_edges`)."""
    import numpy as np

    edge, tone = net.sketch(_as_input(image))
    prob = torch.sigmoid(edge)[0, 0].contiguous().numpy()
    tone = torch.sigmoid(tone)[0, 0].contiguous().numpy().astype(np.float32)
    rest = tuple(s for s in scales if s != 1)
    if len(rest) == len(tuple(scales)):  # 1 not among the scales: the outline ignores this pass
        return predict_edges(net, image, scales), tone
    if rest:
        prob = (prob + predict_edges(net, image, rest) * len(rest)) / (len(rest) + 1)
    return prob.astype(np.float32), tone


@torch.no_grad()
def predict_heads(net: PiDiNet, image, scales=(1.0,), *, want=("boundary", "lines", "tone")) -> dict:
    """Every head's map, (H, W) float32 in [0, 1], of a float32 RGB [0, 1] photo (H, W, 3), one
    encoder pass per scale: ``"boundary"`` (probability of an object outline), ``"lines"``
    (probability that an artist draws a line; only with a line head) and ``"tone"`` (pencil ink;
    only with a tone head, at scale 1 or the first scale). The boundary and line maps are
    averaged over ``scales``. Photos under 8 px a side are padded (edge values) for the pass."""
    import cv2
    import numpy as np

    h, w = image.shape[:2]
    acc: dict = {}
    tone_scale = 1.0 if 1.0 in tuple(float(s) for s in scales) else float(scales[0])
    for s in scales:
        if not (0.1 <= float(s) <= 4):
            raise ValueError(f"scales must be in [0.1, 4], got {s!r}")
        size = (max(1, round(w * s)), max(1, round(h * s)))
        im = image if s == 1 else cv2.resize(image, size, interpolation=cv2.INTER_AREA if s < 1 else cv2.INTER_LINEAR)
        if im.ndim == 2:
            im = im[..., None]
        ph, pw = max(0, 8 - im.shape[0]), max(0, 8 - im.shape[1])
        if ph or pw:
            im = np.pad(im, ((0, ph), (0, pw), (0, 0)), mode="edge")
        out = net.heads(_as_input(im), want=tuple(want))
        for k, v in out.items():
            if k not in want or (k == "tone" and float(s) != tone_scale):
                continue
            p = torch.sigmoid(v)[0, 0].contiguous().numpy()[: size[1], : size[0]]
            if p.shape != (h, w):
                p = cv2.resize(p, (w, h), interpolation=cv2.INTER_LINEAR)
            if k == "tone":
                acc[k] = p.astype(np.float32)
            else:
                acc[k] = acc.get(k, 0) + p / len(scales)
    return {k: np.asarray(v, np.float32) for k, v in acc.items()}


class EdgeDetector:
    """Photo -> boundary probability with a trained :class:`PiDiNet` (folded for speed).

    Example:
        >>> import numpy as np
        >>> from gan import EdgeDetector, DEFAULT_EDGES
        >>> det = EdgeDetector() if DEFAULT_EDGES.exists() else None
        >>> det is None or det(np.full((40, 48, 3), 0.5, np.float32)).shape == (40, 48)
        True
    """

    def __init__(self, path=None):
        self.path = DEFAULT_EDGES if path is None else path
        self.net, self.meta = load_edges(self.path, fold=True)
        self.net = self.net.to(memory_format=torch.channels_last)

    def heads(self, image, *, scales=(1.0,), want=("boundary", "lines", "tone")) -> dict:
        """Every head's map from one encoder pass per scale (:func:`predict_heads`)."""
        return predict_heads(self.net, self._photo(image), scales=tuple(scales), want=tuple(want))

    @property
    def has_lines(self) -> bool:
        """Whether the checkpoint has a line head trained on artists' lines (:meth:`lines`)."""
        return self.net.line_head is not None

    @property
    def has_tone(self) -> bool:
        """Whether the checkpoint has a tone head (:meth:`sketch` needs one)."""
        return self.net.tone_head is not None

    @staticmethod
    def _photo(image):
        """The photo as every entry point prepares it (:func:`sketchcore.prepare_image`, RGB)."""
        from sketchcore.photo import prepare_image

        return prepare_image(image, mode="rgb").image

    def __call__(self, image, *, scales=(1.0,)):
        return predict_edges(self.net, self._photo(image), scales=tuple(scales))

    def sketch(self, image, *, scales=(1.0,)):
        """(boundary probability, tone ink), both (H, W) float32, from one encoder pass
        (:func:`predict_sketch`); a ValueError if the checkpoint has no tone head."""
        if not self.has_tone:
            raise ValueError(f"{self.path}: this outline checkpoint has no tone head "
                             "(train one with python -m gan.train_tone, or use tone_weight=0)")
        return predict_sketch(self.net, self._photo(image), scales=tuple(scales))


_EDGE_CACHE: dict = {}


def cached_edge_detector(path=None) -> EdgeDetector:
    """One :class:`EdgeDetector` per checkpoint per process."""
    from pathlib import Path

    key = str(DEFAULT_EDGES if path is None else Path(path).resolve())
    if key not in _EDGE_CACHE:
        _EDGE_CACHE[key] = EdgeDetector(path)
    return _EDGE_CACHE[key]
