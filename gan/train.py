"""``python -m gan.train`` / ``torchrun -m gan.train``: the same flags as ``sketchify train``."""

from __future__ import annotations

import sys


def main(argv=None) -> int:
    from ._train import config_from_args, train

    cfg = config_from_args(argv)
    res = train(cfg)
    print(res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
