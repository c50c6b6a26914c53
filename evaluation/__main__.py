"""``python -m evaluation COMMAND ...``: the evaluation's command lines.

    python -m evaluation compare PHOTOS... -o REPORT_DIR [...]   (also ``sketchify compare``)
    python -m evaluation bsds --method fdog --bsds ROOT [...]
    python -m evaluation cufs --cufs ROOT [...]
"""

from __future__ import annotations

import sys

COMMANDS = ("compare", "bsds", "cufs")


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        print(__doc__.strip(), file=sys.stderr)
        return 0 if argv[:1] in (["-h"], ["--help"]) else 2
    import importlib

    return importlib.import_module(f"evaluation.{argv[0]}").main(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
