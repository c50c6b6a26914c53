"""Stage B v1 networks: the two-head U-Net translator and the 70x70 PatchGAN discriminator.

The generator follows the U-Net of pix2pix (Isola et al. 2017, https://doi.org/10.1109/CVPR.2017.632)
at a laptop-sized width: the input is the photo plus the Stage A maps (edge maps E and the tone
map T, see :mod:`gan.translator.inputs`); one shared decoder ends in two 1x1 heads, the outline map O and
the tone map H, both ink in [0, 1] (sigmoid). The discriminator is pix2pix's 70x70 PatchGAN,
conditional on the photo (photo and drawing concatenated).
"""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["UNetTranslator", "PatchDiscriminator", "init_weights"]


def _block(cin, cout):
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
    )


class UNetTranslator(nn.Module):
    """Two-head U-Net: (B, in_channels, H, W) in [0, 1] -> {"outline", "tone"} (B, 1, H, W) ink
    (plus ``"outline_logit"``, the pre-sigmoid outline, for a numerically stable BCE).

    Args:
        in_channels: photo (3) + Stage A maps (see :func:`gan.input_channels`).
        base: channels at full resolution; doubled per level up to ``16 * base``.
        depth: number of 2x down-samplings; H and W need not be multiples of ``2**depth``
            (inputs are padded by reflection and the output cropped back).
    """

    def __init__(self, in_channels: int = 6, base: int = 16, depth: int = 4):
        super().__init__()
        if in_channels < 1 or base < 1 or depth < 1:
            raise ValueError("in_channels, base and depth must be >= 1")
        self.in_channels, self.base, self.depth = in_channels, base, depth
        ch = [min(base * 2**i, base * 16) for i in range(depth + 1)]
        self.enc = nn.ModuleList([_block(in_channels, ch[0])] +
                                 [_block(ch[i], ch[i + 1]) for i in range(depth)])
        self.up = nn.ModuleList([nn.ConvTranspose2d(ch[i + 1], ch[i], 2, stride=2) for i in range(depth)])
        self.dec = nn.ModuleList([_block(2 * ch[i], ch[i]) for i in range(depth)])
        self.outline_head = nn.Conv2d(ch[0], 1, 1)
        self.tone_head = nn.Conv2d(ch[0], 1, 1)

    def forward(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        if x.ndim != 4 or x.shape[1] != self.in_channels:
            raise ValueError(f"expected input (B, {self.in_channels}, H, W), got {tuple(x.shape)}")
        h, w = x.shape[-2:]
        m = 2**self.depth
        ph, pw = (-h) % m, (-w) % m
        if ph or pw:
            mode = "reflect" if h > ph and w > pw else "replicate"
            x = nn.functional.pad(x, (0, pw, 0, ph), mode=mode)
        skips = []
        for i, enc in enumerate(self.enc):
            x = enc(x if i == 0 else nn.functional.max_pool2d(x, 2))
            skips.append(x)
        for i in reversed(range(self.depth)):
            x = self.up[i](x)
            x = self.dec[i](torch.cat([x, skips[i]], 1))
        lo = self.outline_head(x)[..., :h, :w]
        return {"outline": torch.sigmoid(lo), "outline_logit": lo,
                "tone": torch.sigmoid(self.tone_head(x)[..., :h, :w])}


class PatchDiscriminator(nn.Module):
    """The 70x70 PatchGAN of pix2pix: C64-C128-C256-C512 (4x4 convs, LeakyReLU 0.2, batch
    norm except on the first), then a 1-channel map of patch logits.

    ``width`` scales the channel counts (64 in the paper). ``forward(cond, drawing)``
    concatenates the photo and the drawing (conditional GAN); ``features`` returns the
    intermediate activations for feature matching.
    """

    def __init__(self, in_channels: int = 4, width: int = 64, n_layers: int = 3):
        super().__init__()
        layers = [nn.Sequential(nn.Conv2d(in_channels, width, 4, 2, 1), nn.LeakyReLU(0.2, True))]
        c = width
        for i in range(1, n_layers + 1):
            c2 = width * min(2**i, 8)
            stride = 2 if i < n_layers else 1
            layers.append(nn.Sequential(nn.Conv2d(c, c2, 4, stride, 1, bias=False), nn.BatchNorm2d(c2),
                                        nn.LeakyReLU(0.2, True)))
            c = c2
        layers.append(nn.Conv2d(c, 1, 4, 1, 1))
        self.layers = nn.ModuleList(layers)

    def features(self, cond: torch.Tensor, drawing: torch.Tensor) -> list[torch.Tensor]:
        x = torch.cat([cond, drawing], 1) * 2 - 1  # [0, 1] -> [-1, 1] at the GAN's edge
        out = []
        for layer in self.layers:
            x = layer(x)
            out.append(x)
        return out

    def forward(self, cond: torch.Tensor, drawing: torch.Tensor) -> torch.Tensor:
        return self.features(cond, drawing)[-1]


def init_weights(net: nn.Module, gain: float = 0.02, generator: torch.Generator | None = None) -> nn.Module:
    """pix2pix initialisation: N(0, gain) convolutions, N(1, gain) batch-norm scales."""
    for m in net.modules():
        if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d)):
            with torch.no_grad():
                m.weight.normal_(0.0, gain, generator=generator)
                if m.bias is not None:
                    m.bias.zero_()
        elif isinstance(m, nn.BatchNorm2d):
            with torch.no_grad():
                m.weight.normal_(1.0, gain, generator=generator)
                m.bias.zero_()
    if isinstance(net, UNetTranslator):
        # prior on the heads: ink is sparse (outline p ~ 0.1, tone p ~ 0.2 before training)
        with torch.no_grad():
            net.outline_head.bias.fill_(-2.2)
            net.tone_head.bias.fill_(-1.4)
    return net
