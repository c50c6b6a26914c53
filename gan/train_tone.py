"""``python -m gan.train_tone``: train the tone head on the outline network's frozen encoder
(see :mod:`gan._tonetrain`)."""

from __future__ import annotations

import sys

from ._tonetrain import main

if __name__ == "__main__":
    sys.exit(main())
