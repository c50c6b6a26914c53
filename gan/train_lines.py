"""``python -m gan.train_lines``: train the line head (artists' lines) on the outline network's
frozen encoder (see :mod:`gan.edges.line_trainer`)."""

from __future__ import annotations

import sys

from .edges.line_trainer import main

if __name__ == "__main__":
    sys.exit(main())
