"""A sweep directory read back: its runs grouped by task, method and lesion, each with its oracle bound.

A run is one sample (one seed). Runs whose other options differ (say two sweeps into one
directory with different --episodes) are kept apart as different *studies* of a task; --seed is
what varies within a study (with the injury, stimulation and learner seeds it sets). A seed
pinned with --injury-seed or --stim-seed (the f-hat seed study: one brain, several learner seeds)
is an option like any other, so those runs are a study of their own and do not join the sweep
whose seeds vary every injury. A study's world is its --perturb (each perturbation level is a
study); studies that differ only in it form a *robustness group*.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from copac_cpp.experiments import run
from copac_cpp.experiments.run_options import non_defaults, pass_through_actions
from copac_cpp.experiments.sweep_plan import oracle_key

SEED_DESTS = ("injury_seed", "stim_seed", "learner_seed")
WORLD_DEST = "perturb"
BAR_EPISODE = 25  # the paper's bar chart and claims: after 25 online episodes


@dataclass
class Run:
    path: str
    summary: dict
    args: dict
    commit: str | None
    oracle: dict | None = None  # the injury's oracle summary, when the sweep ran it

    @property
    def healthy(self) -> float:
        return self.summary["healthy_return"]

    @property
    def injured(self) -> float:
        return self.summary["injured_return"]

    @property
    def oracle_return(self) -> float | None:
        return None if self.oracle is None else self.oracle.get("oracle_return")


@dataclass
class Study:
    """One task under one set of options: runs by method and lesion."""

    task: str
    options: dict  # non-default run options shared by its runs
    runs: dict = field(default_factory=lambda: defaultdict(lambda: defaultdict(list)))  # method -> lesion -> [Run]

    @property
    def title(self) -> str:
        extra = ", ".join(f"{k.replace('_', '-')} {v}" for k, v in sorted(self.options.items()))
        return self.task + (f" ({extra})" if extra else "")

    @property
    def slug(self) -> str:
        from copac_cpp.experiments.sweep_plan import short_hash

        return self.task + (f"-{short_hash(self.options)}" if self.options else "")

    def methods(self) -> list[str]:
        return ordered_methods([m for m in self.runs if self.all_runs(m)])

    def lesions(self) -> list[float]:
        return sorted({lesion for by_lesion in self.runs.values() for lesion, runs in by_lesion.items() if runs})

    def all_runs(self, method: str) -> list[Run]:
        by_lesion = self.runs.get(method, {})  # get: asking about a method must not add it
        return [r for lesion in sorted(by_lesion) for r in by_lesion[lesion]]

    def episodes(self) -> int:
        """The online episodes of the study's runs (the last evaluation index)."""
        return min(len(r.summary["eval_returns"]) - 1 for m in self.runs for r in self.all_runs(m))


def claim_episode(study: Study) -> int:
    """Episode 25, or the last episode of a shorter study."""
    return min(BAR_EPISODE, study.episodes())


def ordered_methods(names) -> list[str]:
    """run.METHODS' order first, then any other names alphabetically."""
    known = [m for m in run.METHODS if m in names]
    return known + sorted(set(names) - set(known))


def _read_json(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def load_sweep(root: str | Path) -> list[Study]:
    """Every finished run under root/runs (with its request.json) and every oracle under root/oracle."""
    root = Path(root)
    oracles = {}
    for summary_path in sorted(root.glob("oracle/**/summary.json")):
        request = _read_json(summary_path.parent / "request.json")
        summary = _read_json(summary_path)
        if request and summary:
            oracles[json.dumps(request["key"], sort_keys=True)] = summary
    actions = pass_through_actions(run.build_parser())
    studies: dict[tuple, Study] = {}
    for summary_path in sorted(root.glob("runs/**/summary.json")):
        request = _read_json(summary_path.parent / "request.json")
        summary = _read_json(summary_path)
        if not request or not summary or request.get("kind") != "run":
            continue
        args = request["args"]
        provenance = _read_json(summary_path.parent / "provenance.json") or {}
        key = oracle_key(argparse.Namespace(**args, out="-"))
        r = Run(
            str(summary_path.parent.relative_to(root)),
            summary,
            args,
            provenance.get("commit"),
            oracles.get(json.dumps(key, sort_keys=True)),
        )
        options = non_defaults(actions, args)
        study_key = (args["task"], json.dumps(options, sort_keys=True))
        study = studies.setdefault(study_key, Study(args["task"], options))
        study.runs[args["method"]][float(args["lesion"])].append(r)
    for study in studies.values():  # plain dicts from here on: a lookup never adds an entry
        study.runs = {m: dict(by_lesion) for m, by_lesion in study.runs.items()}
    return [studies[k] for k in sorted(studies)]


def world(study: Study) -> dict:
    """The study's perturbation as Task.set_perturbation's arguments ({} for the nominal world)."""
    return run.perturbation(argparse.Namespace(perturb=study.options.get(WORLD_DEST) or []))


@dataclass
class RobustnessGroup:
    """One task's studies that differ only in the world: (perturbation, study) by level."""

    task: str
    options: dict  # the shared options, --perturb left out
    levels: list[tuple[dict, Study]]

    @property
    def title(self) -> str:
        return Study(self.task, self.options).title

    @property
    def slug(self) -> str:
        return Study(self.task, self.options).slug

    def scales(self) -> list[str]:
        """The perturbation parameters the levels change (gravity_scale, obs_scale)."""
        return sorted({name for level, _ in self.levels for name in level})


def robustness_groups(studies: list[Study]) -> list[RobustnessGroup]:
    """Every group of more than one perturbation level (the nominal world counts as one)."""
    groups: dict[tuple, RobustnessGroup] = {}
    for study in studies:
        options = {k: v for k, v in study.options.items() if k != WORLD_DEST}
        key = (study.task, json.dumps(options, sort_keys=True))
        groups.setdefault(key, RobustnessGroup(study.task, options, [])).levels.append((world(study), study))
    out = []
    for key in sorted(groups):
        group = groups[key]
        if len(group.levels) > 1:
            names = group.scales()  # by scale, the nominal world at 1
            group.levels.sort(key=lambda level: tuple(level[0].get(name, 1.0) for name in names))
            out.append(group)
    return out


@dataclass
class SeedGroup:
    """Runs of one method, lesion and brain (injury and stimulation seeds) that differ in the learner."""

    method: str
    lesion: float
    injury_seed: int
    stim_seed: int
    runs: list[Run]  # by learner seed

    def same_episodes(self) -> bool:
        """Whether every run had the same --seed, so the same training start states and evaluation
        episodes (run.eval_seed): then only the learner differs."""
        return len({r.args["seed"] for r in self.runs}) == 1


def seed_groups(study: Study) -> list[SeedGroup]:
    """The f-hat seed study inside a study: runs sharing method, lesion, injury seed and stimulation
    seed with at least two learner seeds."""
    out = []
    for method in study.methods():
        for lesion in sorted(study.runs[method]):
            brains: dict[tuple, list[Run]] = defaultdict(list)
            for r in study.runs[method][lesion]:
                brains[(r.summary["injury_seed"], r.summary["stim_seed"])].append(r)
            for (injury_seed, stim_seed), runs in sorted(brains.items()):
                if len({r.summary["learner_seed"] for r in runs}) > 1:
                    runs = sorted(runs, key=lambda r: (r.summary["learner_seed"], r.args["seed"]))
                    out.append(SeedGroup(method, lesion, injury_seed, stim_seed, runs))
    return out


def sweep_invocations(root: str | Path) -> list[dict]:
    """The commands and commits DIR/sweep.json recorded."""
    return _read_json(Path(root) / "sweep.json") or []
