"""Every shell command quoted in docs/results.md still parses.

The commands are the code spans and the lines of fenced blocks that start with
``python benchmarks/X.py``, ``python -m MODULE`` or ``sketchify ...`` (``python -c`` snippets
and a leading ``VAR=value`` environment are allowed; the snippets are skipped). For each one the
script or module must exist and its argparse must accept the arguments. Nothing runs after the
parse: ``argparse.ArgumentParser.parse_args`` / ``parse_known_args`` parse for real, then raise
a private exception, so no photo is read, no network trained and nothing written. Placeholders
such as ``path/to/BSDS500``, ``DIR`` or ``MODEL`` parse as the strings they are.

A command that names a program without arguments (``python -m gan.train_lines``,
``sketchify trace``) is a reference to that program: only its existence is checked.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import inspect
import re
import shlex
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "results.md"

_ENV = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")
_FENCE = re.compile(r"^\s*(```+|~~~+)")
_SPAN = re.compile(r"(`+)(.+?)\1", re.S)


def _words(text: str) -> list[str] | None:
    """The words of one command, without a leading environment, or None if it is not one of
    the commands this test checks."""
    try:
        words = shlex.split(text, comments=True)
    except ValueError:
        return None
    while words and _ENV.match(words[0]):
        words = words[1:]
    if len(words) >= 2 and words[0] == "python" and (
            words[1] == "-m" or words[1].startswith("benchmarks/")):
        return words
    if words and words[0] == "sketchify":
        return words
    return None


def doc_commands(text: str) -> list[str]:
    """The commands quoted in a markdown text, in order: fenced-block lines (with ``\\``
    continuations joined) and inline code spans."""
    found, prose, fence = [], [], None
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _FENCE.match(line)
        if m and fence is None:
            fence = m.group(1)[0] * 3
            prose.append("")  # a fence ends the paragraph before it
        elif fence is not None and line.strip().startswith(fence):
            fence = None
        elif fence is not None:
            cmd = line
            while cmd.rstrip().endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd = cmd.rstrip()[:-1] + " " + lines[i].strip()
            if _words(cmd) is not None:
                found.append(" ".join(cmd.split()))
        else:
            prose.append(line)
        i += 1
    for para in "\n".join(prose).split("\n\n"):
        for span in _SPAN.finditer(para):
            cmd = " ".join(span.group(2).split())
            if _words(cmd) is not None:
                found.append(cmd)
    return found


COMMANDS = doc_commands(DOC.read_text(encoding="utf-8"))


class _Parsed(Exception):
    """Raised by the patched parser once the arguments parsed: nothing runs after it."""


@pytest.fixture
def parse_only(monkeypatch):
    """parse_args / parse_known_args parse for real and then raise _Parsed (the calls argparse
    makes inside a parse, for subparsers or parse_args itself, go through unchanged)."""
    real_args = argparse.ArgumentParser.parse_args
    real_known = argparse.ArgumentParser.parse_known_args
    depth = [0]

    def parse_args(self, args=None, namespace=None):
        depth[0] += 1
        try:
            real_args(self, args, namespace)
        finally:
            depth[0] -= 1
        raise _Parsed

    def parse_known_args(self, args=None, namespace=None):
        if depth[0]:
            return real_known(self, args, namespace)
        depth[0] += 1
        try:
            real_known(self, args, namespace)
        finally:
            depth[0] -= 1
        raise _Parsed

    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", parse_args)
    monkeypatch.setattr(argparse.ArgumentParser, "parse_known_args", parse_known_args)


_SCRIPTS: dict[Path, object] = {}


def _script(path: Path):
    """A benchmark script imported by path (once: its top level only imports and defines)."""
    if path not in _SCRIPTS:
        spec = importlib.util.spec_from_file_location(f"_docs_command_{path.stem}", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        _SCRIPTS[path] = mod
    return _SCRIPTS[path]


def _module(name: str):
    """What ``python -m name`` runs: the module, or a package's ``__main__``."""
    mod = importlib.import_module(name)
    if not hasattr(mod, "main") and hasattr(mod, "__path__"):
        mod = importlib.import_module(name + ".__main__")
    return mod


def _program(words: list[str]):
    """(callable taking the argument list, the arguments, program name) for one command."""
    if words[0] == "sketchify":
        from sketchify import cli

        args = words[1:]
        if not args or (len(args) == 1 and args[0] in cli.SUBCOMMANDS):  # a name, not a command
            return None, [], "sketchify"
        if args[0] not in cli.SUBCOMMANDS and not args[0].startswith("-"):
            args = ["sketch"] + args  # 'sketchify INPUT -o OUT' is 'sketchify sketch ...'
        if args[0] in ("train", "train-painter", "serve"):  # parsed by the command itself
            return cli.main, args, "sketchify"
        return (lambda argv: cli.build_parser().parse_args(argv)), args, "sketchify"
    if words[1] == "-m":
        mod, args = _module(words[2]), words[3:]
        prog = words[2]
    else:
        path = ROOT / words[1]
        assert path.is_file(), f"{words[1]} does not exist"
        mod, args = _script(path), words[2:]
        prog = words[1]
    main = getattr(mod, "main", None)
    assert callable(main), f"{prog} has no main()"
    if inspect.signature(main).parameters:
        return main, args, prog
    return (lambda argv: main()), args, prog  # reads sys.argv, set below


def test_the_doc_quotes_commands():
    assert len(COMMANDS) >= 20, COMMANDS
    assert any(c.startswith("python -m ") for c in COMMANDS)
    assert any(c.startswith("python benchmarks/") for c in COMMANDS)


def test_the_extractor_joins_continuations_and_skips_snippets():
    text = ("A `python -c \"print(1)\"` snippet, `sketchify.sketch()` and\n"
            "`OMP_NUM_THREADS=1 python benchmarks/x.py --n 2`.\n\n"
            "```bash\npython -m pkg.mod --a 1 \\\n    --b 2  # a comment\n```\n")
    assert doc_commands(text) == ["python -m pkg.mod --a 1 --b 2 # a comment",
                                  "OMP_NUM_THREADS=1 python benchmarks/x.py --n 2"]
    assert _words(doc_commands(text)[0]) == ["python", "-m", "pkg.mod", "--a", "1", "--b", "2"]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[:90])
def test_command_parses(command, parse_only, monkeypatch, capsys):
    words = _words(command)
    run, args, prog = _program(words)
    if not args:  # a program named, not a command to run: it exists (checked above)
        return
    monkeypatch.setattr(sys, "argv", [prog] + list(args))
    try:
        run(list(args))
    except _Parsed:
        return
    except SystemExit as exc:
        pytest.fail(f"argparse refused the command in docs/results.md (exit {exc.code}):\n"
                    f"  {command}\n{capsys.readouterr().err}")
    pytest.fail(f"{prog} returned without parsing its arguments: {command}")


def test_a_refused_option_is_caught(parse_only, monkeypatch):
    """The check itself: an option the script does not have ends in argparse's exit 2."""
    run, args, prog = _program(["python", "benchmarks/bench_filters.py", "--no-such-option", "1"])
    monkeypatch.setattr(sys, "argv", [prog] + args)
    with pytest.raises(SystemExit) as exc:
        run(args)
    assert exc.value.code == 2
    run, args, _ = _program(["sketchify", "photo.jpg", "-o", "out.png", "--no-such-option"])
    with pytest.raises(SystemExit):
        run(args)
