"""An experiment's configuration as a dataclass, from the command line, a YAML file or Python.

An experiment declares its options once, in its argparse parser. ``config_class(parser, name)``
makes the matching dataclass (one keyword field per option, with the option's default), so that

- ``parse(parser, cls, argv)`` builds it from the command line, where ``--config FILE.yaml`` supplies
  values that the flags after it override;
- ``cls(task=..., out=...)`` builds it in Python: one experiment calls another with these objects,
  never with argv lists, and the options' choices are checked the same way;
- ``as_yaml_dict(config)`` is what a run writes back as ``config.yaml``; that file read with
  ``--config`` gives the same configuration (keys the run adds beside its options, such as the
  learner settings it used, are ignored when read back; any other unknown key is an error).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import yaml

# config.yaml keys a run writes beside its options (derived, for the record); read back, they are ignored
RECORD_ONLY_KEYS = ("config", "eval_first_seed", "settings", "algorithm")


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction) and a.dest != "config"]


def config_class(parser: argparse.ArgumentParser, name: str, module: str) -> type:
    """A frozen, keyword-only dataclass with one field per option of ``parser``; required options
    have no default. Its instances check each option's choices. Assign it to ``module``'s
    attribute ``name`` so that its instances pickle (the sweep sends them to workers)."""
    actions = {a.dest: a for a in _options(parser)}
    fields = []
    for dest, action in actions.items():
        if action.required:
            fields.append((dest, object))
        else:
            default = action.default
            if isinstance(default, list):  # a mutable default: a fresh copy per instance
                fields.append((dest, object, dataclasses.field(default_factory=lambda d=default: list(d))))
            else:
                fields.append((dest, object, dataclasses.field(default=default)))

    def check_choices(self) -> None:
        for dest, action in actions.items():
            value = getattr(self, dest)
            if action.choices is None or value is None:
                continue
            values = value if isinstance(value, (list, tuple)) else [value]
            bad = [v for v in values if v not in action.choices]
            if bad:
                raise ValueError(
                    f"{action.option_strings[0]}: {bad[0]!r} is not one of " f"{', '.join(map(str, action.choices))}"
                )

    cls = dataclasses.make_dataclass(
        name, fields, frozen=True, kw_only=True, namespace={"__post_init__": check_choices}
    )
    cls.__module__ = module
    return cls


def add_config_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config",
        metavar="FILE.yaml",
        help="option values from a YAML mapping (e.g. a run's config.yaml); flags given " "after it override them",
    )


def _yaml_values(parser: argparse.ArgumentParser, path: str) -> dict:
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"--config {path}: no such file")
    try:
        values = yaml.safe_load(file.read_text())
    except yaml.YAMLError as e:
        raise ValueError(f"--config {path}: not valid YAML ({e})") from None
    if not isinstance(values, dict):
        raise ValueError(f"--config {path}: should be a mapping of option names to values")
    known = {a.dest for a in _options(parser)}
    values = {str(k).replace("-", "_"): v for k, v in values.items()}
    unknown = sorted(set(values) - known - set(RECORD_ONLY_KEYS))
    if unknown:
        raise ValueError(f"--config {path}: unknown option {unknown[0]!r}; options: {', '.join(sorted(known))}")
    return {k: v for k, v in values.items() if k in known}


def parse(parser: argparse.ArgumentParser, cls: type, argv=None):
    """``cls`` from the command line; ``--config FILE`` values first, then the flags override them.
    Exits with the parser's usage message on bad input, like argparse."""
    pre = argparse.ArgumentParser(add_help=False)
    add_config_option(pre)
    known, _ = pre.parse_known_args(argv)
    if known.config:
        try:
            defaults = _yaml_values(parser, known.config)
        except ValueError as e:
            parser.error(str(e))
        parser.set_defaults(**defaults)
        for action in parser._actions:  # a required option the file provides is no longer required
            if action.dest in defaults:
                action.required = False
    args = parser.parse_args(argv)
    values = {k: v for k, v in vars(args).items() if k != "config"}
    try:
        return cls(**values)
    except ValueError as e:
        parser.error(str(e))


def as_yaml_dict(config) -> dict:
    """The configuration as plain YAML-able values (config.yaml's option part)."""
    return dataclasses.asdict(config)
