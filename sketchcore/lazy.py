"""The one lazy-import mechanism of the packages: names that a package exports but imports only
on first use (so that ``import filters`` or ``import gan`` does not import torch, and
``import sketchify.web`` does not import FastAPI).

    __getattr__, __dir__ = lazy_exports(__name__, {"EdgeDetector": "edges", "PiDiNet": "edges"})

at the end of a package's ``__init__.py`` (PEP 562): ``pkg.EdgeDetector`` imports
``pkg.edges`` the first time and returns its ``EdgeDetector``; ``dir(pkg)`` lists the lazy names
too.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ["lazy_exports"]


def lazy_exports(package: str, names: dict):
    """(``__getattr__``, ``__dir__``) for the package ``package``: each name in ``names`` comes
    from the submodule ``names[name]`` (relative to the package) when first asked for."""
    names = dict(names)

    def __getattr__(name):
        if name in names:
            return getattr(importlib.import_module(f".{names[name]}", package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__
