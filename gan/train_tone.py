"""``python -m gan.train_tone``: train the tone head on the outline network's frozen encoder
(see :mod:`gan.edges.tone_trainer`)."""

from __future__ import annotations

import sys

from .edges.tone_trainer import main

if __name__ == "__main__":
    sys.exit(main())
