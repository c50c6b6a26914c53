"""The package layering, read from the source with ``ast`` (see "How the code is laid out" in
the README): each package imports only the packages below it, and never another package's
private (``_``) modules."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: package -> the packages of ours it may import (one way, bottom to top)
ALLOWED = {
    "sketchcore": set(),
    "filters": {"sketchcore"},
    "vectorize": {"sketchcore", "filters"},
    "painting": {"sketchcore", "filters", "vectorize"},
    "gan": {"sketchcore", "filters", "vectorize", "painting"},
    "sketchify": {"sketchcore", "filters", "vectorize", "painting", "gan"},
    "evaluation": {"sketchcore", "filters", "vectorize", "painting", "gan", "sketchify"},
}
OURS = set(ALLOWED)


def _imports(path: Path, root: Path = ROOT):
    """(line, imported module) of every import in a file, relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    rel = path.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = parts[: len(parts) - node.level + (1 if path.name == "__init__.py" else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            yield node.lineno, mod
            for a in node.names:  # "from gan import _model" reaches a private module too
                yield node.lineno, f"{mod}.{a.name}"


def _files():
    for pkg in sorted(OURS):
        d = ROOT / pkg
        if d.is_dir():
            for f in sorted(d.rglob("*.py")):
                yield pkg, f


def violations(pkg: str, path: Path, root: Path = ROOT) -> list[str]:
    bad = []
    for line, mod in _imports(path, root):
        top, *rest = mod.split(".")
        if top not in OURS or top == pkg:
            continue
        where = f"{path.relative_to(root)}:{line}"
        if top not in ALLOWED[pkg]:
            bad.append(f"{where} imports {mod} ({pkg} may import only {sorted(ALLOWED[pkg]) or 'nothing of ours'})")
        elif any(p.startswith("_") and not p.startswith("__") for p in rest):
            bad.append(f"{where} imports {mod}, a private module of {top}")
    return bad


@pytest.mark.parametrize("pkg,path", list(_files()), ids=lambda v: str(v.relative_to(ROOT)) if isinstance(v, Path) else v)
def test_imports_follow_the_layers(pkg, path):
    bad = violations(pkg, path)
    assert not bad, "\n".join(bad)


def test_benchmarks_use_public_names_only():
    bad = []
    for f in sorted((ROOT / "benchmarks").glob("*.py")):
        for line, mod in _imports(f):
            top, *rest = mod.split(".")
            if top in OURS and any(p.startswith("_") and not p.startswith("__") for p in rest):
                bad.append(f"{f.relative_to(ROOT)}:{line} imports {mod}")
    assert not bad, "\n".join(bad)


def test_the_checker_sees_a_violation(tmp_path):
    """The test itself must be able to fail: an upward import and a private import are caught,
    relative imports resolved."""
    (tmp_path / "filters").mkdir()
    probe = tmp_path / "filters" / "probe.py"
    probe.write_text("from sketchify import sketch\nfrom vectorize._fit import x\nfrom . import _gauss\n"
                     "from sketchcore.checks import check_range\n")
    bad = violations("filters", probe, tmp_path)
    lines = {b.split(":")[1].split(" ")[0] for b in bad}
    assert lines == {"1", "2"}, bad  # the upward import and the private one; not lines 3 and 4
    assert any("imports sketchify" in b for b in bad) and any("vectorize._fit" in b for b in bad)


#: the package each tests/ folder belongs to (its tests may reach that package's private names)
TEST_HOMES = {"sketchcore": "sketchcore", "filters": "filters", "vectorize": "vectorize", "painting": "painting",
              "gan": "gan", "sketchify": "sketchify", "evaluation": "evaluation", "web": "sketchify",
              "plotter": "sketchify"}


def test_tests_use_only_public_names_of_other_packages():
    """A test of one package reaches another package only through its public names, like the
    code does (a refactor inside a package then breaks only that package's own tests)."""
    bad = []
    for f in sorted((ROOT / "tests").rglob("*.py")):
        rel = f.relative_to(ROOT / "tests")
        home = TEST_HOMES.get(rel.parts[0]) if len(rel.parts) > 1 else None
        for line, mod in _imports(f):
            top, *rest = mod.split(".")
            if top in OURS and top != home and any(p.startswith("_") and not p.startswith("__") for p in rest):
                bad.append(f"tests/{rel}:{line} imports {mod}")
    assert not bad, "tests reaching another package's private names:\n" + "\n".join(bad)
