"""Command lines from config dataclasses: one ``--field-name VALUE`` flag per field.

The flag's type follows the field's annotation: ``bool`` (true/false, yes/no, on/off, 1/0),
``int``, ``float`` or ``str``; an optional field (``int | None``) also takes ``none``. A flag
that is not given leaves the field's default, and the dataclass's own checks
(``__post_init__``) judge the values: a refused value is a usage error (exit status 2) that
names the flag's field, not a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses

from .checkpoints import load_config

__all__ = ["parse_bool", "add_dataclass_flags", "dataclass_from_args", "run_main"]

_TRUE, _FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off")


def parse_bool(text) -> bool:
    """``true/yes/on/1`` -> True, ``false/no/off/0`` -> False (any case); anything else is refused."""
    t = str(text).strip().lower()
    if t in _TRUE:
        return True
    if t in _FALSE:
        return False
    raise argparse.ArgumentTypeError(f"expected true or false (yes/no, on/off, 1/0), got {text!r}")


def _optional(parse):
    def parse_or_none(text):
        return None if str(text).strip().lower() == "none" else parse(text)

    parse_or_none.__name__ = parse.__name__  # argparse names the type in its messages
    return parse_or_none


_METAVAR = {parse_bool: "BOOL", int: "N", float: "X", str: "TEXT"}


def _field_type(f: dataclasses.Field):
    """(parser, optional) of a field: its annotation (a string under ``from __future__ import
    annotations``, else a type) read as bool, int, float or str, and whether it admits None."""
    t = f.type.__name__ if isinstance(f.type, type) else str(f.type)
    t = t.replace("typing.", "").replace("Optional[", "None | ").rstrip("]")
    parts = {p.strip() for p in t.split("|")}
    optional = "None" in parts
    parts.discard("None")
    base = parts.pop() if len(parts) == 1 else "str"
    return {"bool": parse_bool, "int": int, "float": float}.get(base, str), optional


def _default(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    return None


def add_dataclass_flags(ap: argparse.ArgumentParser, cls, *, helps: dict | None = None, required=()) -> None:
    """Add one ``--field-name`` flag per field of the dataclass ``cls`` to ``ap``; its help is
    ``helps[name]`` (or ``cls.FIELD_HELP[name]``) and the field's default. A flag not given is
    absent from the parsed namespace (the dataclass default applies); the fields in
    ``required`` must be given."""
    helps = {**getattr(cls, "FIELD_HELP", {}), **(helps or {})}
    for f in dataclasses.fields(cls):
        parse, optional = _field_type(f)
        text = f"{helps.get(f.name, f.name.replace('_', ' '))} (default: {_default(f)!r})"
        ap.add_argument("--" + f.name.replace("_", "-"), dest=f.name, type=_optional(parse) if optional else parse,
                        default=argparse.SUPPRESS, required=f.name in required, metavar=_METAVAR[parse],
                        help=text.replace("%", "%%"))


def dataclass_from_args(cls, argv=None, *, prog: str, description: str | None = None, required=(),
                        helps: dict | None = None, config_flag: bool = False):
    """Parse ``argv`` (default ``sys.argv[1:]``) into an instance of the dataclass ``cls``.

    Every field is a flag (:func:`add_dataclass_flags`); ``required`` fields must be given.
    ``config_flag`` adds ``--config JSON``: a saved ``config.json`` to start from, which the
    other flags override. A value the dataclass refuses (a ValueError from its checks) exits
    with argparse's usage error.

    Example:
        >>> from dataclasses import dataclass
        >>> @dataclass
        ... class Cfg:
        ...     steps: int = 10
        ...     lr: float = 0.1
        ...     name: str = ""
        ...     resume: bool = True
        >>> dataclass_from_args(Cfg, ["--steps", "3", "--resume", "no"], prog="demo")
        Cfg(steps=3, lr=0.1, name='', resume=False)
    """
    ap = argparse.ArgumentParser(prog=prog, description=description)
    if config_flag:
        if "config" in {f.name for f in dataclasses.fields(cls)}:
            raise ValueError(f"{cls.__name__} has a field named 'config': it cannot take --config JSON")
        ap.add_argument("--config", metavar="JSON", default=None,
                        help="a config.json to start from (the other flags override it)")
    add_dataclass_flags(ap, cls, helps=helps, required=required)
    given = vars(ap.parse_args(argv))
    path = given.pop("config", None)
    base = load_config(cls, path) if path else {}
    try:
        return cls(**{**base, **given})
    except ValueError as e:
        ap.error(str(e))


def run_main(cls, train, argv=None, *, prog: str, description: str | None = None, required=()) -> int:
    """A trainer's ``main``: its config from the command line (:func:`dataclass_from_args`),
    then ``train(cfg)``; a missing file or a checkpoint that does not fit is one line on stderr
    and exit status 2, not a traceback."""
    import sys

    from .checkpoints import CheckpointError

    cfg = dataclass_from_args(cls, argv, prog=prog, description=description, required=required)
    try:
        train(cfg)
    except (CheckpointError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0
