"""The feed-forward painter of Im2Painting: photo -> T strokes x 13 parameters in one pass.

Encoder: ResNet-18-style (BasicBlocks 2-2-2-2, 64-128-256-512 channels) on a 128x128 photo,
ending in 512 x 4 x 4 features. Decoders: ``fc`` (D_FC, two fully connected layers; for
abstraction) or ``lstm`` (D_LSTM: FC -> bidirectional LSTM over the T strokes -> FC; for precise
paintings and styles), the paper's two; and ``grid`` (ours, sized for CPU training): a fully
convolutional head on the stride-8/16/32 features pooled to a g x g grid, ``per_cell`` strokes
per cell, each stroke's points as offsets from its cell's centre and its colour as a correction
of the cell's mean colour (see :class:`PainterNet`). Outputs: (B, T, 13) stroke parameters in
[0, 1], in the layout of :func:`painting.params_to_strokes`. Trained without stroke supervision: the loss
(:func:`painting.painter_loss`, the guidance L1 of the configured brush) renders the strokes
and compares them with the photo. ``gan`` imports ``painting`` (which sits below it) for that
loss only.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from .._grow import add_noise, channel_maps

__all__ = ["PainterNet", "grow_painter", "DECODERS"]


class _Basic(nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.c1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.b1 = nn.BatchNorm2d(cout)
        self.c2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.b2 = nn.BatchNorm2d(cout)
        self.skip = (nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))
                     if stride != 1 or cin != cout else nn.Identity())

    def forward(self, x):
        y = torch.relu(self.b1(self.c1(x)))
        return torch.relu(self.b2(self.c2(y)) + self.skip(x))


def _grid_logits(strokes: int) -> torch.Tensor:
    """(T, 13) logits of small horizontal strokes on a ceil(sqrt T)^2 grid (radius half a cell,
    opacity 0.8, mid-gray): the untrained network's strokes. Left at sigmoid(0) = 0.5, every
    stroke would be as wide as the canvas, and each training step would composite every stroke
    at every pixel (16 s a step at batch 8 on one CPU thread, measured)."""
    g = int(np.ceil(np.sqrt(strokes)))
    cy, cx = torch.meshgrid((torch.arange(g) + 0.5) / g, (torch.arange(g) + 0.5) / g, indexing="ij")
    c = torch.stack([cx.reshape(-1), cy.reshape(-1)], 1)[:strokes]
    d = torch.tensor([0.5 / g, 0.0])
    p = torch.cat([c - d, c, c + d, torch.full((strokes, 2), 0.5 / g), torch.full((strokes, 2), 0.8),
                   torch.full((strokes, 3), 0.5)], 1).clamp(1e-3, 1 - 1e-3)
    return torch.log(p) - torch.log1p(-p)


DECODERS = ("fc", "lstm", "grid")


class PainterNet(nn.Module):
    """ResNet-18-style encoder + ``fc``, ``lstm`` or ``grid`` decoder -> (B, strokes, 13) in [0, 1].

    ``width`` scales the channels (64 in ResNet-18); inputs are resized to ``size`` (128).

    The ``grid`` decoder is a spatial prior the paper's decoders must learn: the photo is cut
    into g x g cells (g = ceil(sqrt(strokes / per_cell))); a 3x3 convolution head on the
    stride-8, stride-16 and stride-32 features, each adaptively pooled to g x g, gives
    ``per_cell`` strokes per cell. A stroke's three points lie within ``reach`` cells of its
    cell's centre (tanh), its radii within one cell, its colour is the cell's mean colour
    corrected in logit space. Strokes are drawn layer by layer (every cell's first stroke, then
    every cell's second, ...; the first ``strokes`` of per_cell * g^2). Untrained, it draws the
    direct optimisation's grid initialisation with the cells' colours, so training starts from a
    mosaic rather than from noise."""

    def __init__(self, strokes: int = 300, decoder: str = "fc", width: int = 64, size: int = 128,
                 hidden: int = 512, per_cell: int = 3, reach: float = 1.5):
        super().__init__()
        if decoder not in DECODERS:
            raise ValueError(f"decoder must be one of {DECODERS}, got {decoder!r}")
        if strokes < 1 or width < 1 or size < 32 or per_cell < 1 or not reach > 0:
            raise ValueError("strokes, width, per_cell must be >= 1, size >= 32, reach > 0")
        self.strokes, self.decoder, self.width, self.size, self.hidden = strokes, decoder, width, size, hidden
        self.per_cell, self.reach = int(per_cell), float(reach)
        w = width
        self.stem = nn.Sequential(nn.Conv2d(3, w, 7, 2, 3, bias=False), nn.BatchNorm2d(w), nn.ReLU(True),
                                  nn.MaxPool2d(3, 2, 1))
        layers, c = [], w
        for i, cout in enumerate((w, 2 * w, 4 * w, 8 * w)):
            layers += [_Basic(c, cout, 1 if i == 0 else 2), _Basic(cout, cout, 1)]
            c = cout
        self.layers = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(4)  # 512 x 4 x 4 for a 128 x 128 input at width 64
        feat = 8 * w * 16
        if decoder == "fc":
            self.head = nn.Sequential(nn.Linear(feat, hidden), nn.ReLU(True), nn.Linear(hidden, strokes * 13))
            with torch.no_grad():  # start from small strokes on a grid, as the direct optimisation does
                self.head[-1].weight.mul_(0.1)
                self.head[-1].bias.copy_(_grid_logits(strokes).reshape(-1))
        elif decoder == "grid":
            self.grid = int(np.ceil(np.sqrt(strokes / self.per_cell)))
            self.lat = nn.ModuleList([nn.Conv2d(c_, hidden // 4, 1) for c_ in (2 * w, 4 * w, 8 * w)])
            self.mix = nn.Sequential(nn.Conv2d(3 * (hidden // 4), hidden // 2, 3, 1, 1), nn.ReLU(True))
            self.cell = nn.Conv2d(hidden // 2, self.per_cell * 13, 3, 1, 1)
            from painting import logit

            with torch.no_grad():  # untrained: the grid initialisation (small strokes, opacity 0.8)
                self.cell.weight.mul_(0.1)
                b = torch.zeros(self.per_cell, 13)
                b[:, 0], b[:, 4] = math.atanh(-0.5 / self.reach), math.atanh(0.5 / self.reach)  # +-half a cell in x
                b[:, 6:8] = logit(0.5)  # radius half a cell
                b[:, 8:10] = logit(0.8)
                self.cell.bias.copy_(b.reshape(-1))
        else:
            self.fc_in = nn.Linear(feat, hidden)
            self.pos = nn.Parameter(torch.randn(strokes, hidden) * 0.02)
            self.lstm = nn.LSTM(hidden, hidden // 2, batch_first=True, bidirectional=True)
            self.fc_out = nn.Linear(hidden, 13)

    def forward(self, photo: torch.Tensor) -> torch.Tensor:
        x = nn.functional.interpolate(photo, size=(self.size, self.size), mode="bilinear", align_corners=False)
        if self.decoder == "grid":
            return self._grid_forward(x)
        f = self.pool(self.layers(self.stem(x * 2 - 1))).flatten(1)
        if self.decoder == "fc":
            out = self.head(f).view(-1, self.strokes, 13)
        else:
            h = torch.relu(self.fc_in(f))[:, None] + self.pos[None]
            out = self.fc_out(self.lstm(h)[0])
        return torch.sigmoid(out)

    def _grid_forward(self, x: torch.Tensor) -> torch.Tensor:
        from painting import logit

        F = nn.functional
        y, feats = self.stem(x * 2 - 1), []
        for i, layer in enumerate(self.layers):
            y = layer(y)
            if i in (3, 5, 7):  # the end of each strided stage: strides 8, 16, 32
                feats.append(y)
        g, k = self.grid, self.per_cell
        z = torch.cat([F.adaptive_avg_pool2d(lat(f), g) for lat, f in zip(self.lat, feats)], 1)
        raw = self.cell(self.mix(z)).view(-1, k, 13, g, g).permute(0, 1, 3, 4, 2).reshape(-1, k * g * g, 13)
        cy, cx = torch.meshgrid((torch.arange(g, dtype=x.dtype) + 0.5) / g, (torch.arange(g, dtype=x.dtype) + 0.5) / g,
                                indexing="ij")
        centre = torch.stack([cx, cy], -1).reshape(1, 1, g * g, 2).expand(1, k, g * g, 2).reshape(1, k * g * g, 2)
        pts = centre.repeat(1, 1, 3) + torch.tanh(raw[..., :6]) * (self.reach / g)
        rad = torch.sigmoid(raw[..., 6:8]) / g
        mean = F.adaptive_avg_pool2d(x, g).clamp(1e-3, 1 - 1e-3).flatten(2).transpose(1, 2)  # (B, g*g, 3)
        rgb = torch.sigmoid(raw[..., 10:13] + logit(mean).repeat(1, k, 1))
        out = torch.cat([pts.clamp(0, 1), rad, torch.sigmoid(raw[..., 8:10]), rgb], -1)
        return out[:, : self.strokes]

    @torch.no_grad()
    def paint(self, image: np.ndarray) -> torch.Tensor:
        """(T, 13) stroke parameters for one float32 RGB photo (H, W, 3)."""
        self.eval()
        x = torch.from_numpy(np.ascontiguousarray(np.asarray(image, np.float32)[..., :3].transpose(2, 0, 1)))[None]
        return self(x)[0]


@torch.no_grad()
def grow_painter(net: PainterNet, width: int, *, noise: float = 0.0, seed: int = 0) -> PainterNet:
    """A wider ``grid`` painter that paints the same strokes as ``net`` (Net2Net widening, Chen
    et al. 2016, https://arxiv.org/abs/1511.05641), to go on training a converged network with
    more encoder capacity instead of starting again.

    Every encoder stage (``width``, 2, 4, 8 x ``width`` channels) gets its new channels as
    copies of randomly chosen old ones (seeded): convolutions and batch norms copy the chosen
    output channels, and the next layer divides the weights reading a copied channel by its
    number of copies, so sums are unchanged. A stage has one channel map, so the identity
    shortcuts of the residual blocks stay exact. Batch statistics of copied channels are copies,
    so the function is the same in training mode too. ``noise`` > 0 adds Gaussian noise of that
    fraction of each widened weight's std (breaks the copies' symmetry; 0 keeps the function).

    Example:
        >>> small = PainterNet(8, "grid", width=4).eval()
        >>> big = grow_painter(small, 6).eval()
        >>> x = torch.rand(1, 3, 64, 64)
        >>> bool(torch.allclose(small(x), big(x), atol=1e-5))
        True
    """
    if net.decoder != "grid":
        raise ValueError(f"grow_painter widens grid painters, not {net.decoder!r} ones")
    width = int(width)
    if width < net.width:
        raise ValueError(f"width can only grow: {net.width} -> {width}")
    with torch.random.fork_rng(devices=[]):  # every weight is overwritten: leave the global stream alone
        new = PainterNet(net.strokes, "grid", width, net.size, hidden=net.hidden, per_cell=net.per_cell,
                         reach=net.reach)
    gen = torch.Generator().manual_seed(int(seed))
    maps, counts = channel_maps(net.width, width, (1, 2, 4, 8), gen)

    def noisy(w):
        return add_noise(w, noise, gen)

    def conv(dst, src, s_in, s_out):  # weights (out, in, k, k): out channels copied, inputs split
        w = src.weight
        if s_out is not None:
            w = w[maps[s_out]]
        if s_in is not None:
            w = w[:, maps[s_in]] / counts[s_in][maps[s_in]].view(1, -1, 1, 1)
        dst.weight.copy_(noisy(w))
        if src.bias is not None:
            dst.bias.copy_(src.bias if s_out is None else src.bias[maps[s_out]])

    def bn(dst, src, s):
        for k in ("weight", "bias", "running_mean", "running_var"):
            getattr(dst, k).copy_(getattr(src, k)[maps[s]])
        dst.num_batches_tracked.copy_(src.num_batches_tracked)

    conv(new.stem[0], net.stem[0], None, 0)
    bn(new.stem[1], net.stem[1], 0)
    s_in = 0
    for i, (ob, nb) in enumerate(zip(net.layers, new.layers)):
        s_out = i // 2  # two blocks per stage
        conv(nb.c1, ob.c1, s_in, s_out)
        bn(nb.b1, ob.b1, s_out)
        conv(nb.c2, ob.c2, s_out, s_out)
        bn(nb.b2, ob.b2, s_out)
        if isinstance(ob.skip, nn.Sequential):
            conv(nb.skip[0], ob.skip[0], s_in, s_out)
            bn(nb.skip[1], ob.skip[1], s_out)
        s_in = s_out
    for lat_new, lat_old, s in zip(new.lat, net.lat, (1, 2, 3)):
        conv(lat_new, lat_old, s, None)
    new.mix.load_state_dict(net.mix.state_dict())
    new.cell.load_state_dict(net.cell.state_dict())
    return new
