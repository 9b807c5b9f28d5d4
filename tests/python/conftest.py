"""Shared fixtures."""

import importlib.machinery
import json
import sys
import types
from pathlib import Path

import pytest

from copac_cpp.experiments import run

STAND_IN_ORACLE_RETURN = -200.0


def install_stand_in_oracle(monkeypatch) -> list:
    """An oracle module with the agreed contract (parse_args like run.py's; run writes summary.json)
    whose bound is a constant: enough to test the wiring of the sweep and the report, nothing else.
    Returns the list of the args it was run with."""
    calls = []
    module = types.ModuleType("copac_cpp.experiments.oracle")
    module.__spec__ = importlib.machinery.ModuleSpec(module.__name__, None)
    module.parse_args = lambda argv: run.build_parser().parse_args(argv)

    def oracle_run(args):
        calls.append(args)
        seeds = run.seeds(args)
        summary = dict(
            task=args.task,
            lesion=args.lesion,
            stim_dim=args.stim_dim,
            seed=args.seed,
            injury_seed=seeds["injury_seed"],
            stim_seed=seeds["stim_seed"],
            eval_episodes=args.eval_episodes,
            eval_first_seed=run.eval_seed(args.seed),
            healthy_return=-100.0,
            injured_return=-1000.0,
            oracle_return=STAND_IN_ORACLE_RETURN,
            oracle_std=1.0,
            oracle_returns=[STAND_IN_ORACLE_RETURN] * args.eval_episodes,
            planning_return=None,
            wall_s=0.0,
        )
        Path(args.out).mkdir(parents=True)
        (Path(args.out) / "summary.json").write_text(json.dumps(summary))
        return summary

    module.run = oracle_run
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return calls


@pytest.fixture
def stand_in_oracle(monkeypatch):
    return install_stand_in_oracle(monkeypatch)
