"""``python -m gan.train_edges``: train the Stage B v2 outline network (see :mod:`gan.edges.edge_trainer`)."""

from __future__ import annotations

import sys

from .edges.edge_trainer import main

if __name__ == "__main__":
    sys.exit(main())
