"""The training toolkit every trainer in ``gan`` shares (torch is imported only where needed).

* :mod:`.args` — a config dataclass becomes a command line: one ``--field-name VALUE`` flag per
  field (bool, int, float, str, optional ``X | None``), :func:`dataclass_from_args`;
* :mod:`.checks` — the range checks of the config fields (``__post_init__``): at least N,
  positive, within a range, one of a few choices;
* :mod:`.checkpoints` — checkpoint files: written atomically, read back with their format
  checked (:class:`CheckpointError` names the file and the reason), the run's ``config.json``;
* :mod:`.logs` — the ``log.jsonl`` of a run (one JSON record a line, flushed at once) and the
  means of the losses between two records;
* :mod:`.schedule` — the learning rate: linear warm-up, then cosine decay (with warm restarts).
"""

from __future__ import annotations

from .args import add_dataclass_flags, dataclass_from_args, parse_bool, run_main
from .checkpoints import (CheckpointError, jsonable, load_config, load_training_state, read_checkpoint,
                          save_checkpoint, write_config)
from .checks import require_at_least, require_choice, require_in_range, require_positive
from .logs import JsonlLog, StepMeter, read_jsonl
from .schedule import lr_at, warmup_cosine

__all__ = ["add_dataclass_flags", "dataclass_from_args", "parse_bool", "run_main", "CheckpointError", "jsonable", "load_config",
           "load_training_state", "read_checkpoint", "save_checkpoint", "write_config", "require_at_least",
           "require_choice", "require_in_range", "require_positive", "JsonlLog", "StepMeter", "read_jsonl",
           "warmup_cosine", "lr_at"]
