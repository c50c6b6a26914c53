"""Checkpoint files of the outline network: :func:`save_edges` / :func:`load_edges`, and the
network shipped with the package (:data:`DEFAULT_EDGES`)."""

from __future__ import annotations

from pathlib import Path

from .._training.checkpoints import CheckpointError, jsonable, read_checkpoint, save_checkpoint
from .network import PiDiNet
from .runtime import DEFAULT_EDGES

__all__ = ["save_edges", "load_edges", "DEFAULT_EDGES"]

_FORMAT = "sketchify-edges"
#: the format of ``python -m gan.train_edges``'s own checkpoints (``last.pt``, ``best.pt``)
TRAIN_FORMAT = "sketchify-edges-train"


def save_edges(path, net: PiDiNet, *, extra: dict | None = None) -> Path:
    """Write an inference checkpoint of the outline network (atomically): weights (unfolded,
    so training can go on from it), its tone and line heads if it has them, architecture and
    ``extra`` (command, data, val numbers)."""
    arch = {"width": net.width, "dil": net.dil, "layout": net.layout, "conv": net.conv}
    if net.stages != 4:
        arch["stages"] = net.stages
    if net.context_from:
        arch["context_from"] = net.context_from
    if net.tone_head is not None:
        arch["tone_width"] = net.tone_head.width
    if net.line_head is not None:
        arch["line_width"] = net.line_head.width
    if net.line_stages is not None:
        arch["line_stages"] = len(net.line_stages) // 4
    blob = {"format": _FORMAT, "version": 1, "arch": arch,
            "model": {k: v.cpu() for k, v in net.state_dict().items()},
            "extra": jsonable(extra)}
    return save_checkpoint(Path(path), blob)


def load_edges(path, *, fold: bool = True) -> tuple[PiDiNet, dict]:
    """(network in eval mode, metadata) from :func:`save_edges` or a training checkpoint of
    ``python -m gan.train_edges``. ``fold`` turns every PDC into a plain convolution.
    Raises :class:`gan.CheckpointError` naming the file and the reason."""
    p = Path(path)
    blob = read_checkpoint(p, (_FORMAT, TRAIN_FORMAT), "outline-network")
    try:
        if blob["format"] == _FORMAT:
            arch = blob["arch"]
        else:
            c = blob["config"]
            arch = {"width": c["width"], "dil": c["dil"], "conv": c.get("conv", "depthwise"),
                    "stages": c.get("stages", 4), "context_from": c.get("context_from", 0)}
        net = PiDiNet(arch["width"], arch["dil"], layout=arch.get("layout"), conv=arch.get("conv", "depthwise"),
                      stages=int(arch.get("stages", 4)), context_from=int(arch.get("context_from", 0)))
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
