"""The house's measurable floor (read from the source with ``ast``): in the seven packages no
module is over 600 lines and no function over 100, so that every module can be read in one
sitting and every function on a screen or two. ``checkpoints/`` holds at most 10 MB (finished
runs leave the tree; ``checkpoints/README.md`` names the commit that holds them)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sketchcore", "filters", "vectorize", "painting", "gan", "sketchify", "evaluation")
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100


def _modules():
    for pkg in PACKAGES:
        yield from sorted((ROOT / pkg).rglob("*.py"))


@pytest.mark.parametrize("path", list(_modules()), ids=lambda p: str(p.relative_to(ROOT)))
def test_modules_and_functions_stay_readable(path):
    src = path.read_text(encoding="utf-8")
    n = src.count("\n")
    assert n <= MAX_MODULE_LINES, f"{path.relative_to(ROOT)} has {n} lines (at most {MAX_MODULE_LINES})"
    long = [(node.name, node.end_lineno - node.lineno + 1) for node in ast.walk(ast.parse(src))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"{path.relative_to(ROOT)}: functions over {MAX_FUNCTION_LINES} lines: {long}"


def test_checkpoints_stay_small():
    import subprocess

    try:
        out = subprocess.run(["git", "ls-files", "-s", "checkpoints"], cwd=ROOT, capture_output=True, text=True,
                             timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        pytest.skip("git is not available")
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    tracked = [ROOT / line.split("\t", 1)[1] for line in out.stdout.splitlines() if "\t" in line]
    size = sum(p.stat().st_size for p in tracked if p.is_file())
    assert size <= 10 * 2 ** 20, f"checkpoints/ tracks {size / 2 ** 20:.1f} MB (at most 10 MB)"


def test_every_package_is_in_the_wheel():
    """``pip install .`` (the core install, CI's second venv) ships only the packages that
    pyproject.toml lists: a new subpackage left out would be missing from the wheel."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for pkg in PACKAGES for p in (ROOT / pkg).rglob("__init__.py")}
    assert found <= listed, f"packages missing from pyproject.toml [tool.setuptools] packages: {sorted(found - listed)}"


def test_test_modules_have_unique_names():
    """pytest imports test files without packages (rootdir-relative basenames): two test files
    of one name in two folders stop the whole run at collection."""
    from collections import Counter

    names = Counter(p.name for p in (ROOT / "tests").rglob("test_*.py"))
    assert not [n for n, c in names.items() if c > 1], f"test files with the same name: {names.most_common(3)}"
