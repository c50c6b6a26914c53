"""Checkpoints of the v1 translator and inference on photos (:class:`Translator`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from .._training.checkpoints import CheckpointError, jsonable, read_checkpoint, save_checkpoint
from .inputs import make_input
from .nets import UNetTranslator

__all__ = ["save_translator", "load_translator", "Translator", "cached_translator", "DEFAULT_MODEL"]

#: the model shipped with the package (see gan/weights/MODEL_CARD.md)
DEFAULT_MODEL = Path(__file__).resolve().parents[1] / "weights" / "learned.pt"
_FORMAT = "sketchify-translator"
#: the format of a training run's ``last.pt`` (``python -m gan.train``), also readable here
TRAIN_FORMAT = "sketchify-train"


def save_translator(path, net: UNetTranslator, *, use_stage_a: bool, extra: dict | None = None,
                    half: bool = False) -> Path:
    """Write a generator-only checkpoint (atomically): weights, architecture, and ``extra``
    (config, validation numbers...). ``half`` stores float16 weights (half the size)."""
    sd = {k: (v.half() if half and v.is_floating_point() else v).cpu() for k, v in net.state_dict().items()}
    blob = {"format": _FORMAT, "version": 1,
            "arch": {"in_channels": net.in_channels, "base": net.base, "depth": net.depth,
                     "use_stage_a": bool(use_stage_a)},
            "model": sd, "extra": jsonable(extra)}
    return save_checkpoint(path, blob)


def _read(path) -> dict:
    hint = (" (the shipped model is missing from this install; reinstall sketchify or pass "
            "--model PATH)") if Path(path) == DEFAULT_MODEL else ""
    return read_checkpoint(path, (_FORMAT, TRAIN_FORMAT), "translator", hint=hint)


def load_translator(path=None, device="cpu") -> tuple[UNetTranslator, dict]:
    """(network in eval mode, checkpoint metadata) from a file of :func:`save_translator` or a
    training checkpoint. Raises :class:`CheckpointError` with the file and the reason."""
    blob = _read(DEFAULT_MODEL if path is None else path)
    arch = blob.get("arch", {})
    try:
        net = UNetTranslator(arch["in_channels"], arch["base"], arch["depth"])
        net.load_state_dict({k: v.float() for k, v in blob["model"].items()})
    except (KeyError, RuntimeError, TypeError) as e:
        raise CheckpointError(f"{path}: checkpoint does not match the translator ({e})") from e
    return net.to(device).eval(), {"arch": arch, **blob.get("extra", {})}


class Translator:
    """Photo -> (outline ink, tone ink) with a trained :class:`UNetTranslator`.

    Example:
        >>> import numpy as np
        >>> from gan import Translator
        >>> tr = Translator()  # the shipped model
        >>> out = tr(np.full((64, 80, 3), 0.5, np.float32))
        >>> out["outline"].shape, out["tone"].shape
        ((64, 80), (64, 80))
    """

    def __init__(self, path=None, device="cpu"):
        self.net, self.meta = load_translator(path, device)
        self.device = device
        self.use_stage_a = bool(self.meta["arch"].get("use_stage_a", True))
        self._last = (None, None)  # (digest of the last image, its result)

    @torch.no_grad()
    def __call__(self, image: np.ndarray) -> dict[str, np.ndarray]:
        """Outline and tone of ``image``; the same image twice in a row (e.g. a style and an
        edge map of one photo) runs the network once (keyed by a digest of the pixels)."""
        import hashlib

        a = np.ascontiguousarray(image)
        key = (a.shape, a.dtype.str, hashlib.blake2b(a.tobytes(), digest_size=16).digest())
        if self._last[0] == key:
            return {k: v.copy() for k, v in self._last[1].items()}
        x = torch.from_numpy(make_input(a, self.use_stage_a))[None].to(self.device)
        out = self.net(x)
        res = {k: out[k][0, 0].float().cpu().numpy() for k in ("outline", "tone")}
        self._last = (key, res)
        return {k: v.copy() for k, v in res.items()}


_CACHE: dict = {}


def cached_translator(path=None) -> Translator:
    """One :class:`Translator` per checkpoint path per process (styles, benchmarks and the
    comparison share it instead of loading the model again)."""
    key = str(DEFAULT_MODEL if path is None else Path(path).resolve())
    if key not in _CACHE:
        _CACHE[key] = Translator(path)
    return _CACHE[key]
