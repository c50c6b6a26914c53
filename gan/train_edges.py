"""``python -m gan.train_edges``: train the Stage B v2 outline network (see :mod:`gan._edgetrain`)."""

from __future__ import annotations

import sys

from ._edgetrain import main

if __name__ == "__main__":
    sys.exit(main())
