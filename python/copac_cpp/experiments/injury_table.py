"""How much lesions hurt: returns of each task's brain without stimulation, healthy (p = 0)
and at several lesion levels, over several injury seeds.

    python -m copac_cpp.experiments.injury_table --brain mlp --out runs/injury-mlp
    python -m copac_cpp.experiments.injury_table --brain mrnn --out runs/injury-mrnn

MLP brains (Gym tasks): a fraction p of the layer-2 weights zeroed. Modular RNN brains
(MyoSuite tasks): a fraction p of the M1 units silenced. Writes ``OUT/injury.json`` and
``OUT/injury.md`` (mean ± std over seeds of each seed's mean return over the episodes).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from copac_cpp import _core, task_table
from copac_cpp.coprocessor import make_coprocessor_mdp

BRAINS = tuple(_core.brain_names())  # the C++ brain registry
LESIONS = [0.0, 0.25, 0.5, 0.75, 1.0]
EPISODE_SEED_BASE = 10_000  # the same evaluation episodes for every lesion level


def unstimulated_returns(mdp, episodes: int) -> list[float]:
    returns = []
    zero = np.zeros(mdp.stim_dim)
    for e in range(episodes):
        mdp.reset(EPISODE_SEED_BASE + e)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, _ = mdp.step(zero)
            total += reward
            done = terminated or truncated
        returns.append(total)
    return returns


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--brain", choices=BRAINS, default="mlp")
    p.add_argument("--tasks", nargs="+")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="injury seeds")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for task in args.tasks or task_table.ids(default_brain=args.brain):
        results[task] = {}
        for lesion in LESIONS:
            per_seed = [
                float(
                    np.mean(
                        unstimulated_returns(make_coprocessor_mdp(task, args.brain, lesion, 2, seed), args.episodes)
                    )
                )
                for seed in args.seeds
            ]
            results[task][str(lesion)] = {
                "mean": float(np.mean(per_seed)),
                "std": float(np.std(per_seed)),
                "per_seed": per_seed,
            }
            print(f"{task} p={lesion}: {np.mean(per_seed):.1f} ± {np.std(per_seed):.1f}", flush=True)
    (out / "injury.json").write_text(json.dumps(results, indent=2) + "\n")
    header = "| task | " + " | ".join(f"p = {lesion}" for lesion in LESIONS) + " |"
    lines = [header, "|---" * (len(LESIONS) + 1) + "|"]
    for task, row in results.items():
        cells = [f"{row[str(lesion)]['mean']:.1f} ± {row[str(lesion)]['std']:.1f}" for lesion in LESIONS]
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    (out / "injury.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
