"""``python -m gan.train`` / ``torchrun -m gan.train``: train the v1 translator, the same flags as
``sketchify train`` (see :mod:`gan.translator.trainer`)."""

from __future__ import annotations

import sys


def main(argv=None) -> int:
    from .translator.trainer import config_from_args, train

    cfg = config_from_args(argv)
    res = train(cfg)
    print(res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
