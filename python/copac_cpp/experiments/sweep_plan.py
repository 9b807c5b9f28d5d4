"""What a sweep runs: one job per grid point, and one oracle job per distinct injury.

Each job has a directory under the sweep's root named by its config, readable first and exact
second: ``runs/<task>/<method>/lesion<p>/seed<s>`` and, when any other option differs from
run.py's default, ``-<hash>`` of those options (request.json in the directory spells them out).
An injury's oracle bound lives in ``oracle/<task>/lesion<p>/seed<s>[-<hash>]``; the key is every
option that shapes the patient and its evaluation episodes (run.LEARNER_ONLY_OPTIONS are not).

A sweep with perturbation levels (``--perturb-levels gravity=0.6 none gravity=1.4``) gives each
perturbed run and oracle a directory level between lesion and seed, ``lesion0.5/gravity1.4/seed0``,
and leaves --perturb out of the hash; its nominal level keeps the plain path, so it shares the
runs of a sweep without the axis. Without the axis nothing changes (a --perturb passed through to
every run is hashed like any other option), so directories of earlier sweeps stay valid.
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
from dataclasses import dataclass, field

from copac_cpp.experiments import run
from copac_cpp.experiments.run_options import non_defaults, pass_through_actions, to_argv

KIND_MODULES = {"run": "copac_cpp.experiments.run", "oracle": "copac_cpp.experiments.oracle"}


@dataclass(frozen=True)
class Job:
    kind: str  # "run" or "oracle" (see KIND_MODULES)
    path: str  # the job's directory, relative to the sweep's root
    argv: tuple[str, ...]  # the module's arguments, without --out
    request: dict = field(compare=False, hash=False)  # what a finished directory must have been asked for


def number(x: float) -> str:
    """A lesion as a path component: exact (repr) and without a trailing .0 ("0.5", "0", "1")."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def short_hash(values: dict) -> str:
    return hashlib.sha1(json.dumps(values, sort_keys=True).encode()).hexdigest()[:8]


def _suffix(values: dict) -> str:
    return f"-{short_hash(values)}" if values else ""


def jsonable(value):
    """`value` as JSON gives it back (tuples become lists), so requests compare with what was saved."""
    return json.loads(json.dumps(value))


NOMINAL = ("none", "1")  # a perturbation level spelled so means the unperturbed world


def perturbation_level(text: str) -> list[str]:
    """One --perturb-levels entry as run's --perturb values: "none", "1" or every scale 1 is the
    nominal world ([]); "gravity=1.4" or "gravity=1.4,obs_scale=0.8" (several at once) are checked by run.py."""
    if text.strip().lower() in NOMINAL:
        return []
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise ValueError(f"--perturb-levels: empty level {text!r} (say none for the unperturbed world)")
    scales = run.perturbation(argparse.Namespace(perturb=items))  # a malformed level fails before the sweep plans
    if all(v == 1.0 for v in scales.values()):  # gravity=1: the nominal world, the plain runs' directories
        return []
    return items


def level_component(args) -> str:
    """The directory level of a perturbed run: "gravity1.4" (several joined by "+"); "" when nominal."""
    scales = run.perturbation(args)
    names = {v: k for k, v in run.PERTURBATIONS.items()}
    return "+".join(f"{names[k]}{number(v)}" for k, v in sorted(scales.items()))


def _level_dir(args, perturbation_axis: bool) -> str:
    component = level_component(args) if perturbation_axis else ""
    return f"/{component}" if component else ""


def run_path(args, perturbation_axis: bool = False) -> str:
    extra = non_defaults(pass_through_actions(run.build_parser()), vars(args))
    if perturbation_axis:
        extra.pop("perturb", None)  # the level is in the path
    return (
        f"runs/{args.task}/{args.method}/lesion{number(args.lesion)}{_level_dir(args, perturbation_axis)}"
        f"/seed{args.seed}" + _suffix(extra)
    )


def oracle_key(args) -> dict:
    """The injury a run's patient has: what the oracle bound depends on, normalised so that
    equivalent spellings meet (the resolved brain and seeds; no electrodes for an MLP brain)."""
    key = {k: v for k, v in vars(args).items() if k not in run.LEARNER_ONLY_OPTIONS}
    seeds = run.seeds(args)
    key.update(brain=run.default_brain(args), injury_seed=seeds["injury_seed"], stim_seed=seeds["stim_seed"])
    if key["brain"] != "mrnn":
        key["electrodes"] = None
    return jsonable(key)


def oracle_path(args, perturbation_axis: bool = False) -> str:
    key = oracle_key(args)
    plain = oracle_key(
        run.parse_args(["--task", args.task, "--lesion", number(args.lesion), "--seed", str(args.seed), "--out", "-"])
    )
    extra = {k: v for k, v in key.items() if plain.get(k) != v}
    if perturbation_axis:
        extra.pop("perturb", None)
    return (
        f"oracle/{args.task}/lesion{number(args.lesion)}{_level_dir(args, perturbation_axis)}/seed{args.seed}"
        + _suffix(extra)
    )


def oracle_argv(args) -> list[str]:
    """The oracle's arguments for a run's injury: the run's patient options, its seeds spelled out."""
    actions = [
        a
        for a in pass_through_actions(run.build_parser())
        if a.dest not in run.LEARNER_ONLY_OPTIONS or a.dest == "train_missing"
    ]
    values = dict(vars(args), **{k: v for k, v in run.seeds(args).items() if k != "learner_seed"})
    return ["--task", args.task, "--lesion", number(args.lesion), "--seed", str(args.seed), *to_argv(actions, values)]


def plan(config: dict) -> tuple[list[Job], list[tuple[list[str], str]]]:
    """The jobs of a sweep `config` (tasks, methods, lesions, perturb_levels, seeds, oracle and run.py's
    pass-through options by dest) in grid order, each injury's oracle before its first run; and the
    grid points run.check_args rejects, with its reason."""
    actions = pass_through_actions(run.build_parser())
    options = {a.dest: config[a.dest] for a in actions if a.dest in config}
    levels = config.get("perturb_levels")
    axis = bool(levels)
    if axis:
        if options.get("perturb"):
            raise ValueError(
                f"--perturb {' '.join(options['perturb'])} and --perturb-levels both set the world; "
                "give the levels only"
            )
        options.pop("perturb", None)
    perturbs = [perturbation_level(level) for level in levels] if axis else [None]
    common = to_argv(actions, options)
    jobs, invalid, oracles, paths = [], [], set(), set()
    for task, method, lesion, perturb, seed in itertools.product(
        config["tasks"], config["methods"], config["lesions"], perturbs, config["seeds"]
    ):
        level = ["--perturb", *perturb] if perturb else []
        argv = ["--task", task, "--method", method, "--lesion", number(lesion), "--seed", str(seed), *level, *common]
        args = run.parse_args([*argv, "--out", "-"])
        try:
            run.check_args(args)
        except ValueError as e:
            invalid.append((argv, str(e)))
            continue
        if config.get("oracle"):
            path = oracle_path(args, axis)
            if path not in oracles:
                oracles.add(path)
                o_argv = oracle_argv(args)
                jobs.append(
                    Job(
                        "oracle",
                        path,
                        tuple(o_argv),
                        jsonable({"kind": "oracle", "argv": o_argv, "key": oracle_key(args)}),
                    )
                )
        request = {"kind": "run", "argv": argv, "args": {k: v for k, v in vars(args).items() if k != "out"}}
        path = run_path(args, axis)
        if path in paths:  # two spellings of one level (1 and none, say)
            continue
        paths.add(path)
        jobs.append(Job("run", path, tuple(argv), jsonable(request)))
    return jobs, invalid
