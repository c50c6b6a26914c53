"""The ``sketchify`` command line: a thin layer over the public API.

    sketchify INPUT... -o OUT [--style NAME] [--max-side N] [--set KEY=VALUE ...]
    sketchify demo [-o DIR]
    sketchify styles
    sketchify trace DRAWING... -o OUT.svg
    sketchify train --bsds ROOT --cufs ROOT --synth DIR --out RUN_DIR [--steps N ...]
    sketchify compare PHOTOS... [--methods ...] [--bsds ROOT --split val | --gt DIR | --pairs DIR
                      | --cufs ROOT] -o REPORT_DIR
    sketchify paint PHOTO... -o painting.png|.svg [--strokes 300 --style medium --animation a.gif]
    sketchify batch INPUT... -o OUT/ [--style S] [--svg | --paint] [--workers N | --scheduler ADDR]
    sketchify train-painter --photos DIR --out RUN_DIR [--strokes 300 --decoder fc|lstm|grid --loss-size 64 ...]

How the command line is laid out (each module one concern, read top to bottom):

* this module — :func:`main` (what the command does), :func:`run` (the ``sketchify`` process
  around it), :func:`build_parser` and
  :data:`SUBCOMMANDS`, and the dispatch of the commands that parse their own arguments;
* :mod:`sketchify.cli_tools` — the public helpers other packages' commands use
  (:class:`UsageError`, :func:`check_number`, :func:`expand_inputs`, :class:`OutputPlan`, ...);
* :mod:`sketchify._cli_parser` — one parser builder per subcommand;
* :mod:`sketchify._cli_commands` — the commands (``cmd_sketch``, ``cmd_trace``, ``cmd_paint``,
  ``cmd_batch``, ...);
* :mod:`sketchify._cli_checks` — the option checks the commands share;
* :mod:`sketchify._cli_run` — error lines, exit statuses, the loop over the inputs.
"""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__
from ._cli_commands import (cmd_batch, cmd_demo, cmd_paint, cmd_sketch, cmd_styles,  # noqa: F401
                            cmd_trace, cmd_train, cmd_train_painter)
from ._cli_parser import BUILDERS
from ._cli_run import fail
from .cli_tools import (MAX_SIDE_LIMIT, PAINT_SUFFIXES, SKETCH_SUFFIXES, TRACE_SUFFIXES, OutputPlan,  # noqa: F401
                        UsageError, check_number, check_paths, expand_inputs)

SUBCOMMANDS = ("sketch", "demo", "styles", "trace", "compare", "paint", "batch", "train", "train-painter", "serve")

__all__ = ["main", "build_parser", "SUBCOMMANDS", "PLUGIN_COMMANDS", "UsageError", "check_number", "expand_inputs",
           "OutputPlan", "check_paths", "MAX_SIDE_LIMIT", "SKETCH_SUFFIXES", "TRACE_SUFFIXES", "PAINT_SUFFIXES",
           "cmd_sketch", "cmd_demo", "cmd_styles", "cmd_trace", "cmd_paint", "cmd_batch", "cmd_train",
           "cmd_train_painter"]


class HelpDefaults(argparse.HelpFormatter):
    """Each option's help ends with its default, unless it has none or already says it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (not action.option_strings or "default" in text or action.help == argparse.SUPPRESS
                or action.default in (None, False, True, argparse.SUPPRESS)):
            return text
        return text + " (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """argparse with :class:`HelpDefaults` and a "did you mean" for a misspelt option or choice."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpDefaults)
        super().__init__(*args, **kwargs)

    def _options(self) -> set:
        """The long options of this parser and of its subcommands' parsers."""
        opts = {o for action in self._actions for o in action.option_strings if o.startswith("--")}
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    opts |= sub._options()
        return opts

    def error(self, message):
        import re

        from ._styles import closest, did_you_mean

        if message.startswith("unrecognized arguments:"):
            for flag in (tok.split("=")[0] for tok in message.split(":", 1)[1].split() if tok.startswith("--")):
                match = closest(flag, self._options())
                if match:
                    message += f" ({flag}: did you mean {match!r}?)"
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)$", message)
        if m:
            message += did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)) or m.group(2).split(", "))
        super().error(message)


def build_parser() -> argparse.ArgumentParser:
    """The whole command line: ``sketchify [sketch] INPUT... -o OUT`` and its subcommands."""
    ap = Parser(
        prog="sketchify",
        description="Turn photos into pencil and ink sketches, SVG line art and paintings. "
                    "'sketchify INPUT... -o OUT' is short for 'sketchify sketch INPUT... -o OUT'.")
    ap.add_argument("--version", action="version", version=f"sketchify {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", title="commands")
    for add in BUILDERS:
        add(sub)
    return ap


#: subcommands that live in packages above this one (the judge sits on top of the face), found
#: through the ``sketchify.commands`` entry points of the installed distribution
PLUGIN_COMMANDS = ("compare",)


def _run_plugin(name: str, argv) -> int:
    from importlib.metadata import entry_points

    eps = {ep.name: ep for ep in entry_points(group="sketchify.commands")}
    if name not in eps:
        return fail(f"sketchify {name}", f"the '{name}' command is not installed (reinstall sketchify: "
                                         "pip install -e '.[eval]')")
    return eps[name].load()(list(argv))


def _run(argv) -> int:
    argv = list(argv)
    ap = build_parser()
    if not argv:
        ap.print_help(sys.stderr)
        return 2
    if argv[0] not in SUBCOMMANDS and argv[0] not in ("-h", "--help", "--version"):
        argv = ["sketch"] + argv
    if argv[0] in ("train", "train-painter"):
        return (cmd_train if argv[0] == "train" else cmd_train_painter)(argv[1:])
    if argv[0] == "serve":
        try:
            from .web import main as serve_main
        except ImportError as exc:
            return fail("sketchify serve", f"needs the web extra ({exc}): pip install 'sketchify[web]'")
        return serve_main(argv[1:])
    if argv[0] in PLUGIN_COMMANDS:
        return _run_plugin(argv[0], argv[1:])
    a = ap.parse_args(argv)
    if a.command is None:
        ap.print_help(sys.stderr)
        return 2
    return a.func(a)


def main(argv=None) -> int:
    """Entry point; Ctrl-C ends quietly with exit status 130 (outputs are written atomically,
    so nothing partial is left)."""
    try:
        return _run(sys.argv[1:] if argv is None else argv)
    except KeyboardInterrupt:
        print("sketchify: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 141


def run() -> None:
    """The ``sketchify`` process (the console script and ``python -m sketchify``): :func:`main`,
    then the end of the process without the interpreter's teardown, which frees every module
    and array one at a time: 0.02-0.10 s less of a process of 0.35-2.0 s at 0.25-12 MP
    (``python benchmarks/bench_cold_start.py --exit-cost``, docs/results.md, 2026-12-25). The
    ``atexit`` handlers still run and the standard streams are flushed (the outputs are closed
    already: written atomically). The interpreter ends as usual when Python threads are still
    running (they are joined), under a tracer, a profiler or a coverage tool, where the
    interpreter cannot run the ``atexit`` handlers on request, or when :func:`main` raises
    (``SystemExit`` included)."""
    _end(main())


def _watched() -> bool:
    """A tracer, a profiler or a coverage tool is attached (``sys.settrace`` / ``setprofile``, or a
    ``sys.monitoring`` tool since Python 3.12): it may report at the interpreter's end."""
    mon = getattr(sys, "monitoring", None)
    tools = any(mon.get_tool(i) is not None for i in range(6)) if mon is not None else False
    return sys.gettrace() is not None or sys.getprofile() is not None or tools


def _end(status) -> None:
    import atexit
    import threading

    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)  # CPython's: what its teardown runs first
    if run_exitfuncs is None or _watched() or threading.active_count() > 1:
        sys.exit(status)
    run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more can be said
            pass
    os._exit(status if isinstance(status, int) else (0 if status is None else 1))


if __name__ == "__main__":
    run()
