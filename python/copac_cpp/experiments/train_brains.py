"""Healthy MLP brains and world critics for the five Gym tasks (SPEC 3.1): SAC with 32-32
actor and twin critics, SB3 defaults, the budgets below, several seeds; then a table of
deterministic evaluation returns next to published SB3 SAC results.

    python -m copac_cpp.experiments.train_brains --out runs/brains [--seeds 0 1 2] [--tasks ...]

Each run is ``train_sac`` into ``OUT/<task>/seed<k>``; ``--install`` copies the first seed's
actor and critics to ``models/brains/<task>/`` (what the later experiments load).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

from copac_cpp.experiments import train_sac

# env steps per task: where 32-32 SAC has levelled off on this machine's runs
BUDGETS = {
    "Pendulum-v1": 20_000,
    "LunarLander-v2": 300_000,
    "Swimmer-v4": 300_000,
    "Reacher-v4": 200_000,
    "InvertedDoublePendulum-v4": 200_000,
}
# SB3 SAC (256-256) in the RL Baselines3 Zoo's benchmark.md (one trained agent each, other
# network sizes and budgets): for orientation only. The zoo table has no SAC row for the
# MuJoCo Swimmer, Reacher and InvertedDoublePendulum tasks.
PUBLISHED_SB3 = {
    "Pendulum-v1": "-157.0 ± 88.7 (Pendulum-v0, 20k steps)",
    "LunarLander-v2": "260.4 ± 65.5 (LunarLanderContinuous-v2, 500k steps)",
    "Swimmer-v4": "none published",
    "Reacher-v4": "none published",
    "InvertedDoublePendulum-v4": "none published",
}
REPO_MODELS = Path(__file__).resolve().parents[3] / "models" / "brains"


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description="Train the healthy MLP brains and world critics.")
    p.add_argument("--out", required=True)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--tasks", nargs="+", default=list(BUDGETS))
    p.add_argument("--install", action="store_true", help="copy seed 0's networks to models/brains")
    args = p.parse_args(argv)
    out = Path(args.out)
    rows = []
    for task in args.tasks:
        means = []
        for seed in args.seeds:
            run = out / task / f"seed{seed}"
            summary_path = run / "summary.json"
            if summary_path.exists():
                summary = json.loads(summary_path.read_text())
            else:
                summary = train_sac.main([
                    "--task", task, "--steps", str(BUDGETS[task]), "--hidden", "32", "32",
                    "--seed", str(seed), "--out", str(run),
                ])
            means.append(summary["eval_return_mean"])
            rows.append((task, seed, summary["eval_return_mean"], summary["eval_return_std"],
                         summary["wall_s"]))
        if args.install:
            target = REPO_MODELS / task
            target.mkdir(parents=True, exist_ok=True)
            for name in ("actor.mlp", "critic0.mlp", "critic1.mlp"):
                shutil.copyfile(out / task / f"seed{args.seeds[0]}" / name, target / name)
        rows.append((task, "all", float(np.mean(means)), float(np.std(means)), None))
    lines = ["| task | seed | eval return (10 episodes) | train wall s | published SB3 SAC |",
             "|---|---|---|---|---|"]
    for task, seed, mean, std, wall in rows:
        published = PUBLISHED_SB3[task] if seed == "all" else ""
        wall_text = f"{wall:.0f}" if wall is not None else ""
        label = "mean of seeds" if seed == "all" else str(seed)
        lines.append(f"| {task} | {label} | {mean:.1f} ± {std:.1f} | {wall_text} | {published} |")
    table = "\n".join(lines)
    (out / "results.md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
