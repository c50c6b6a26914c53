"""A run's ``log.jsonl``: one JSON record a line, appended and flushed at once (a resumed run
goes on in the same file; a crash loses no line written), and the means of the losses between
two records."""

from __future__ import annotations

import json
import time
from pathlib import Path

__all__ = ["JsonlLog", "StepMeter", "read_jsonl"]


class JsonlLog:
    """Append records to a JSON-lines file; ``echo`` also prints each one (flushed).

    Example:
        >>> import tempfile, pathlib
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "log.jsonl"
        >>> with JsonlLog(p) as log:
        ...     log.write({"step": 1, "loss": 0.5})
        >>> read_jsonl(p)
        [{'step': 1, 'loss': 0.5}]
    """

    def __init__(self, path, *, echo: bool = False):
        self.path, self.echo = Path(path), echo
        self._f = open(self.path, "a")

    def write(self, rec: dict) -> None:
        line = json.dumps(rec)
        self._f.write(line + "\n")
        self._f.flush()
        if self.echo:
            print(line, flush=True)

    def close(self) -> None:
        self._f.close()

    def __enter__(self) -> "JsonlLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_jsonl(path) -> list[dict]:
    """Every record of a JSON-lines file (blank lines skipped)."""
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


class StepMeter:
    """The losses of the steps since the last record, summed, and the time they took.

    :meth:`add` each step's losses (tensors or numbers); :meth:`record` gives ``{"step", "lr",
    "s_per_step", <each loss's mean, 5 decimals>, "time"}``; :meth:`reset` starts the next
    interval (after the record's own work: validation and checkpoints are not counted).
    """

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self.t0, self.seen, self.acc = time.perf_counter(), 0, {}

    def add(self, losses: dict) -> None:
        self.seen += 1
        for k, v in losses.items():
            self.acc[k] = self.acc.get(k, 0.0) + float(v.detach() if hasattr(v, "detach") else v)

    def record(self, step: int, lr: float) -> dict:
        return {"step": step, "lr": lr, "s_per_step": round((time.perf_counter() - self.t0) / max(1, self.seen), 4),
                **{k: round(v / max(1, self.seen), 5) for k, v in self.acc.items()},
                "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
