"""The world SAC agents of docs/spec.md §3.1 and 4, with the budgets of copac_cpp.task_table, several seeds; then a
table of deterministic evaluation returns next to published SB3 SAC results.

- ``--suite gym``: the five Gym tasks with 32-32 actor and twin critics. The actor is the
  healthy MLP brain, the twin critic the world critic Q.
- ``--suite myo``: the two MyoSuite tasks with 256-256 networks; only the critic is used (the
  healthy brain there is the modular RNN).

    python -m copac_cpp.experiments.train_world_sac --suite gym --out runs/world-gym
    python -m copac_cpp.experiments.train_world_sac --suite myo --out runs/world-myo --seeds 0 \
        --threads 2 --eval-every 10000 --keep-best

Each run is ``train_sac`` into ``OUT/<task>/seed<k>`` (finished runs are read, not redone, and
a C++ task's run stopped short of its budget resumes from its checkpoint);
``--install models/world`` copies the first seed's actor and critics (its best-evaluated ones
with ``--keep-best``) to ``models/world/<task>/``
in the repository, from where the package build ships them (reinstall to use them).
"""

from __future__ import annotations

import argparse
import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from copac_cpp import task_table
from copac_cpp.experiments import config as config_layer
from copac_cpp.experiments import train_sac
from copac_cpp.tasks import PYTHON_TASK_IDS

SUITES = sorted({t.suite for t in task_table.TASKS})


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Train the world SAC agents (brains and critics).")
    p.add_argument("--suite", choices=SUITES, default="gym")
    p.add_argument("--out", required=True)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--tasks", nargs="+", help="a subset of the suite's tasks")
    p.add_argument("--install", metavar="DIR", help="copy the first seed's networks to DIR/<task>/")
    p.add_argument("--threads", type=int, choices=[1, 2], default=1, help="passed to train_sac")
    p.add_argument("--eval-every", type=int, default=0, help="passed to train_sac: a learning curve")
    p.add_argument(
        "--keep-best",
        action="store_true",
        help="passed to train_sac; --install then copies the best-evaluated networks",
    )
    config_layer.add_config_option(p)
    return p


TrainWorldSacConfig = config_layer.config_class(build_parser(), "TrainWorldSacConfig", __name__)


def main(argv=None) -> None:
    p = build_parser()
    try:
        train(config_layer.parse(p, TrainWorldSacConfig, argv))
    except ValueError as e:
        p.error(str(e))


def train(args: TrainWorldSacConfig) -> None:
    """Trains (or reads) every run of the suite, installs, and writes OUT/results.md."""
    suite = task_table.ids(suite=args.suite)
    unknown = set(args.tasks or []) - set(suite)
    if unknown:
        raise ValueError(f"not in suite {args.suite}: {', '.join(sorted(unknown))}")
    out = Path(args.out)
    rows = []
    for task in args.tasks or suite:
        info = task_table.info(task)
        means = []
        for seed in args.seeds:
            run = out / task / f"seed{seed}"
            summary_path = run / "summary.json"
            summary = json.loads(summary_path.read_text()) if summary_path.exists() else None
            if summary is None or summary["env_steps"] < info.sac_budget:
                config = train_sac.TrainSacConfig(
                    task=task,
                    steps=info.sac_budget,
                    hidden=list(info.world_hidden),
                    seed=seed,
                    out=str(run),
                    threads=args.threads,
                )
                if task not in PYTHON_TASK_IDS:  # learning curves and resuming need a C++ task
                    config = replace(
                        config,
                        eval_every=args.eval_every,
                        keep_best=args.keep_best and args.eval_every > 0,
                        resume=(run / "sac.ckpt").exists(),
                    )  # resume: a run stopped short of its budget
                summary = train_sac.train(config)
            means.append(summary["eval_return_mean"])
            rows.append((task, seed, summary["eval_return_mean"], summary["eval_return_std"], summary["wall_s"]))
        if args.install:
            target = Path(args.install) / task
            target.mkdir(parents=True, exist_ok=True)
            source = out / task / f"seed{args.seeds[0]}"
            if (source / "best" / "actor.mlp").exists():
                source = source / "best"
            for name in ("actor.mlp", "critic0.mlp", "critic1.mlp"):
                shutil.copyfile(source / name, target / name)
        rows.append((task, "all", float(np.mean(means)), float(np.std(means)), None))
    lines = ["| task | seed | eval return (10 episodes) | train wall s | published SB3 SAC |", "|---|---|---|---|---|"]
    for task, seed, mean, std, wall in rows:
        published = task_table.info(task).published_sb3 if seed == "all" else ""
        wall_text = f"{wall:.0f}" if wall is not None else ""
        label = "mean of seeds" if seed == "all" else str(seed)
        lines.append(f"| {task} | {label} | {mean:.1f} ± {std:.1f} | {wall_text} | {published} |")
    table = "\n".join(lines)
    (out / "results.md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
