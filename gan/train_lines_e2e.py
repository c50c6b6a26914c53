"""``python -m gan.train_lines_e2e``: fine-tune the line head end to end through the soft SDF
rasterizer against the artist's lines (see :mod:`gan.edges.e2e_trainer`)."""

from __future__ import annotations

import sys

from .edges.e2e_trainer import main

if __name__ == "__main__":
    sys.exit(main())
