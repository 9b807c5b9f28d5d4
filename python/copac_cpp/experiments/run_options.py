"""A single run's options used outside run.py: copied into another parser and turned back into argv.

run.py's parser is the one place a run option is declared. The sweep copies every option it does
not set itself (its grid axes) into its own parser, and hands each run the argv that reproduces
the chosen values; an option added to run.py appears in the sweep without a change here.
"""

from __future__ import annotations

import argparse
import inspect

# The sweep's grid sets these for every run (and --resume, which the sweep decides); the rest of
# run.py's options pass through, except --config, which the sweep does not take (its runs' argv
# spell every option out).
GRID_DESTS = ("task", "method", "lesion", "seed", "out", "resume")


def pass_through_actions(run_parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """run.py's options other than --help, --config and the grid's, in declaration order."""
    return [
        a
        for a in run_parser._actions
        if a.dest not in GRID_DESTS + ("config",) and not isinstance(a, argparse._HelpAction)
    ]


def copy_actions(actions: list[argparse.Action], parser: argparse.ArgumentParser) -> None:
    """Declares `actions` in `parser` with the same flags, types, choices, defaults and help.

    Each action is rebuilt from its own class and the attributes its constructor takes, so any
    argparse action kind (store, store_true, BooleanOptionalAction, ...) copies without a case here.
    """
    for action in actions:
        cls = type(action)
        params = inspect.signature(cls.__init__).parameters
        kwargs = {
            name: getattr(action, name)
            for name in params
            if name not in ("self", "option_strings", "dest") and hasattr(action, name)
        }
        kwargs["required"] = False  # the sweep can always fall back on the run's default
        flags = action.option_strings
        if isinstance(action, argparse.BooleanOptionalAction):  # it adds its --no- flags itself
            flags = [f for f in flags if not f.startswith("--no-")]
        parser.add_argument(*flags, dest=action.dest, action=cls, **kwargs)


def to_argv(actions: list[argparse.Action], values: dict) -> list[str]:
    """The argv that gives `values` (dest -> value) for `actions`; values equal to the default are
    left out, so the argv names only what differs from a plain run."""
    argv: list[str] = []
    for action in actions:
        if action.dest not in values:
            continue
        value = values[action.dest]
        if value == action.default:
            continue
        flag = action.option_strings[0]
        if isinstance(action, argparse._StoreTrueAction):
            argv.append(flag)
        elif isinstance(action, argparse._StoreFalseAction):
            argv.append(flag)
        elif isinstance(action, argparse.BooleanOptionalAction):
            argv.append(flag if value else "--no-" + flag[2:])
        elif isinstance(action, argparse._StoreAction):
            if value is None:
                raise ValueError(f"{flag} cannot be reset to None from the command line")
            if action.nargs in (None, "?"):
                argv += [flag, str(value)]
            else:
                argv += [flag, *(str(v) for v in value)]
        else:
            raise ValueError(f"{flag}: argparse action {type(action).__name__} cannot be passed through")
    return argv


def non_defaults(actions: list[argparse.Action], values: dict) -> dict:
    """dest -> value for the options whose value differs from the run's default."""
    return {a.dest: values[a.dest] for a in actions if a.dest in values and values[a.dest] != a.default}
