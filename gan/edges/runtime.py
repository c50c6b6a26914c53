"""The outline network without PyTorch: its ONNX export run by ONNX Runtime, and the choice of
runtime (:func:`cached_runtime`).

``python -m gan.export_onnx`` writes, beside a checkpoint ``edges.pt``, one ONNX graph per set of
heads the styles read (``edges.boundary.onnx``, ``edges.lines.onnx``,
``edges.boundary+tone.onnx``: ONNX Runtime computes every output of a graph, so a style that
reads the boundary alone would pay for every head in one graph) and a manifest ``edges.onnx.json`` with the
checkpoint's SHA-256, so a stale export (the checkpoint changed since) is never used.

Why: importing PyTorch costs 3-5 s of a fresh process on this project's 2-core machine, ONNX
Runtime 0.2 s, for the same maps (to 1e-4 in logits, checked at export and by
``tests/gan/test_onnx_runtime.py``); and the core install (no torch) draws the ``learned``
styles. The tiles, scales and padding are :func:`gan.edges.heads.heads_of`'s, shared with the
PyTorch path.

No torch here (the export, which needs it, is :mod:`gan.edges.export`).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .heads import HEADS, WHOLE_PIXELS, heads_of

__all__ = ["DEFAULT_EDGES", "OnnxEdgeDetector", "cached_runtime", "onnx_manifest", "onnx_problem", "BACKENDS",
           "GRAPHS", "set_threads", "backend_of", "runtime_problem"]

#: the outline network shipped with the package (see gan/weights/MODEL_CARD_edges.md)
DEFAULT_EDGES = Path(__file__).resolve().parents[1] / "weights" / "edges.pt"
#: ``backend`` values of :func:`cached_runtime` (also the environment variable
#: ``SKETCHIFY_BACKEND``): ``auto`` takes ONNX Runtime where it is installed and the export is
#: current, else PyTorch
BACKENDS = ("auto", "onnx", "torch")
#: the sets of heads exported as graphs of their own (the styles' reads: ``learned`` the
#: boundary, its faces the lines, ``learned-pencil`` the boundary and the tone)
GRAPHS = (("boundary",), ("lines",), ("boundary", "tone"))

_THREADS: dict = {"n": None}


def set_threads(n: int | None) -> None:
    """The threads of every ONNX Runtime session made from now on (None: ONNX Runtime's own
    default, the physical cores); batch workers call it with their share."""
    _THREADS["n"] = None if n is None else max(1, int(n))


def onnx_manifest(path) -> Path:
    """The manifest of the ONNX export beside a checkpoint: ``edges.pt`` -> ``edges.onnx.json``."""
    p = Path(path)
    return p.with_name(p.stem + ".onnx.json")


def graph_file(path, heads) -> Path:
    """The ONNX graph of ``heads`` beside a checkpoint: ``edges.pt`` -> ``edges.boundary+tone.onnx``."""
    p = Path(path)
    return p.with_name(f"{p.stem}.{'+'.join(heads)}.onnx")


_SHA: dict = {}


def _sha256(path: Path) -> str:
    st = path.stat()
    key = (str(path), st.st_size, st.st_mtime_ns)
    if key not in _SHA:
        _SHA[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    return _SHA[key]


def onnx_problem(path=None) -> str | None:
    """Why the ONNX export of the checkpoint ``path`` (default: the shipped one) cannot be used
    (ONNX Runtime not installed, no export, an export of another checkpoint, a graph missing
    or changed), or None when it can."""
    import importlib.util

    pt = DEFAULT_EDGES if path is None else Path(path)
    if importlib.util.find_spec("onnxruntime") is None:
        return "ONNX Runtime is not installed (pip install onnxruntime)"
    man = onnx_manifest(pt)
    if not man.is_file():
        return f"{pt}: no ONNX export beside it ({man.name}; write one: python -m gan.export_onnx --edges {pt})"
    try:
        meta = json.loads(man.read_text())
        if not pt.is_file() or meta["source_sha256"] != _sha256(pt):
            return f"{man}: the export is of another checkpoint than {pt} (run python -m gan.export_onnx again)"
        for g in meta["graphs"].values():
            f = man.with_name(g["file"])
            if not f.is_file() or _sha256(f) != g["sha256"]:
                return f"{f}: missing or changed since the export"
    except (OSError, ValueError, KeyError, TypeError) as e:
        return f"{man}: unreadable ONNX manifest ({e})"
    return None


def _sigmoid(x: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):
        return (1.0 / (1.0 + np.exp(-x))).astype(np.float32)


class OnnxEdgeDetector:
    """Photo -> every head's map with the ONNX export of an outline checkpoint (the interface
    of :class:`gan.EdgeDetector`: :meth:`heads`, ``__call__``, :meth:`sketch`, ``has_lines``,
    ``has_tone``). Sessions are made on first use of each graph.

    Example:
        >>> import numpy as np
        >>> from gan import OnnxEdgeDetector, onnx_problem
        >>> det = OnnxEdgeDetector() if onnx_problem() is None else None
        >>> det is None or det(np.full((40, 48, 3), 0.5, np.float32)).shape == (40, 48)
        True
    """

    def __init__(self, path=None):
        self.path = DEFAULT_EDGES if path is None else Path(path)
        problem = onnx_problem(self.path)
        if problem is not None:
            raise ValueError(problem)
        man = onnx_manifest(self.path)
        self.meta = json.loads(man.read_text())
        self._graphs = {tuple(k.split("+")): man.with_name(g["file"]) for k, g in self.meta["graphs"].items()}
        self._sessions: dict = {}
        self.stride = 2 ** (int(self.meta.get("stages", 4)) - 1)

    @property
    def has_lines(self) -> bool:
        return "lines" in self.meta["heads"]

    @property
    def has_tone(self) -> bool:
        return "tone" in self.meta["heads"]

    def _session(self, heads):
        key = (heads, _THREADS["n"])
        if key not in self._sessions:
            import onnxruntime as ort

            so = ort.SessionOptions()
            so.inter_op_num_threads = 1
            # without the memory pattern (buffers planned for the largest shape seen): a lower
            # peak for the same time (docs/results.md, "The outline network on ONNX Runtime")
            so.enable_mem_pattern = False
            if _THREADS["n"] is not None:
                so.intra_op_num_threads = _THREADS["n"]
            so.log_severity_level = 3
            self._sessions[key] = ort.InferenceSession(str(self._graphs[heads]), so,
                                                       providers=["CPUExecutionProvider"])
        return self._sessions[key]

    def _cover(self, want) -> list:
        """The fewest exported graphs whose heads cover ``want`` (the heads the network has)."""
        need = [k for k in HEADS if k in want and k in self.meta["heads"]]
        for g in self._graphs:  # one graph with exactly these heads
            if sorted(g) == sorted(need):
                return [g]
        out, left = [], set(need)
        while left:  # greedy: the graph giving most of what is left, the smaller on a tie
            g = max(self._graphs, key=lambda g: (len(set(g) & left), -len(g)))
            if not set(g) & left:
                raise ValueError(f"{self.path}: no exported graph gives {sorted(left)}")
            out.append(g)
            left -= set(g)
        return out

    def _run(self, im: np.ndarray, want) -> dict:
        x = np.ascontiguousarray(np.transpose(im, (2, 0, 1))[None], dtype=np.float32)
        out = {}
        for g in self._cover(want):
            for k, v in zip(g, self._session(g).run(list(g), {"x": x})):
                if k in want:
                    out[k] = _sigmoid(v[0, 0])
        return out

    @staticmethod
    def _photo(image):
        from sketchcore.photo import prepare_image

        return prepare_image(image, mode="rgb").image

    def heads(self, image, *, scales=(1.0,), want=HEADS) -> dict:
        """Every head's map from one pass per scale (as :func:`gan.predict_heads`). After a
        photo too large to run whole, the sessions are let go: ONNX Runtime keeps the memory of
        its largest pass in its arena until then, on top of the drawing's own memory."""
        photo = self._photo(image)
        try:
            return heads_of(self._run, photo, tuple(scales), want=tuple(want), stride=self.stride)
        finally:
            if photo.shape[0] * photo.shape[1] * max(float(s) for s in scales) ** 2 > WHOLE_PIXELS:
                self._sessions.clear()

    def __call__(self, image, *, scales=(1.0,)):
        return self.heads(image, scales=scales, want=("boundary",))["boundary"]

    def sketch(self, image, *, scales=(1.0,)):
        """(boundary probability, tone ink), as :meth:`gan.EdgeDetector.sketch`."""
        if not self.has_tone:
            raise ValueError(f"{self.path}: this outline checkpoint has no tone head")
        tone = self.heads(image, scales=(1.0,), want=("boundary", "tone"))
        if tuple(scales) == (1.0,):
            return tone["boundary"], tone["tone"]
        return self(image, scales=scales), tone["tone"]


def backend_of(backend: str | None = None, path=None) -> str:
    """The runtime ``backend`` names (None: ``$SKETCHIFY_BACKEND``, else ``auto``) for the
    checkpoint ``path``: ``onnx`` or ``torch``; a ValueError saying what to install when neither
    can run it, or when the asked one cannot."""
    import importlib.util

    b = os.environ.get("SKETCHIFY_BACKEND", "auto") if backend is None else backend
    if b not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {b!r}")
    problem = onnx_problem(path) if b in ("auto", "onnx") else None
    if b == "onnx" and problem is not None:
        raise ValueError(f"backend 'onnx': {problem}")
    if b == "onnx" or (b == "auto" and problem is None):
        return "onnx"
    if importlib.util.find_spec("torch") is None:
        if b == "torch":
            raise ValueError("backend 'torch': PyTorch is not installed: pip install 'sketchify[torch]'")
        raise ValueError(f"the 'learned' styles need ONNX Runtime (with the network's ONNX export) or PyTorch: "
                         f"{problem}; or pip install 'sketchify[torch]'")
    return "torch"


def runtime_problem(path=None) -> str | None:
    """None when the checkpoint ``path`` (default: the shipped one) can run on the runtime
    :func:`backend_of` chooses, else its reason (what to install), without importing either."""
    try:
        backend_of(None, path)
    except ValueError as e:
        return str(e)
    return None


_CACHE: dict = {}


def cached_runtime(path=None, backend: str | None = None):
    """One detector per checkpoint and asked runtime per process: an :class:`OnnxEdgeDetector`
    or a :class:`gan.EdgeDetector` (PyTorch), as :func:`backend_of` chooses on the first call
    (later calls read no file)."""
    asked = os.environ.get("SKETCHIFY_BACKEND", "auto") if backend is None else backend
    key = (str(DEFAULT_EDGES if path is None else Path(path).resolve()), asked)
    if key not in _CACHE:
        if backend_of(asked, path) == "onnx":
            _CACHE[key] = OnnxEdgeDetector(path)
        else:
            from .predict import cached_edge_detector

            _CACHE[key] = cached_edge_detector(path)
    return _CACHE[key]
