"""Growing a trained outline network (Net2Net, Chen et al. 2016,
https://arxiv.org/abs/1511.05641): more channels, dense PDCs or a fifth stage, the same function."""

from __future__ import annotations

import torch

from .._grow import add_noise, channel_maps
from .network import PiDiNet

__all__ = ["grow_pidinet"]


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
    if stages > net.stages:
        new = _with_new_stages(net, stages, seed)
        return new if conv == net.conv else grow_pidinet(new, conv=conv, noise=noise, seed=seed)
    new = PiDiNet(width, net.dil, layout=net.layout, conv=conv, stages=net.stages, context_from=net.context_from)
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
    for s in range(net.stages):
        if net.ctx is not None and s >= net.context_from:  # a context module reads the stage
            new.ctx[s].load_state_dict({k: v for k, v in net.ctx[s].state_dict().items()
                                        if not k.startswith("0.reduce.weight")}, strict=False)
            new.ctx[s][0].reduce.weight.copy_(read(net.ctx[s][0].reduce.weight, s))
            new.side[s].load_state_dict(net.side[s].state_dict())
        else:  # a plain side reads the stage
            new.side[s].weight.copy_(read(net.side[s].weight, s))
            new.side[s].bias.copy_(net.side[s].bias)
    new.fuse.load_state_dict(net.fuse.state_dict())
    return new


def _with_new_stages(net: PiDiNet, stages: int, seed: int) -> PiDiNet:
    """``net`` with more stages: the old modules copied, the new stages' default initialisation
    (seeded), the new sides' fusion weights 0 (the fused map unchanged); no tone head."""
    with torch.random.fork_rng(devices=[]):  # the new stage's default initialisation, seeded
        torch.manual_seed(int(seed))
        new = PiDiNet(net.width, net.dil, layout=net.layout, conv=net.conv, stages=stages,
                      context_from=net.context_from)
    state = new.state_dict()
    for k, v in net.state_dict().items():
        if k.startswith("tone_head."):
            continue  # not carried over (see grow_pidinet)
        if k == "fuse.weight":
            state[k] = torch.cat([v, torch.zeros(1, stages - net.stages, 1, 1)], 1)
        else:
            state[k] = v
    new.load_state_dict(state)
    return new
