"""The world SAC policy acting on observations d steps old: what the healthy modular RNN's
imitation is up against. The RNN's observation enters AIP, AIP reaches only F5 and F5 reaches M1,
whose rates the head reads, so its action at step t can depend on observations up to t - 2 only
(t - 1 with the input in F5, t with it in M1).

    python -m copac_cpp.experiments.delayed_expert --task myoElbowPose1D6MRandom-v0 --delays 0 1 2 3

Prints the mean ± std return over the evaluation seeds train_mrnn uses, per delay.
"""

from __future__ import annotations

import argparse

import numpy as np

import copac_cpp
from copac_cpp import brains, task_table
from copac_cpp.experiments.train_mrnn import EVAL_SEED_BASE, Expert


def delayed_episode(task, expert, seed, delay):
    """One episode in which the expert sees the observation of `delay` steps ago (the first
    observation until there is an older one)."""
    obs = task.reset(seed)
    seen, total, done = [obs] * (delay + 1), 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = task.step(expert(seen[0])[0])
        seen = seen[1:] + [obs]
        total += reward
        done = terminated or truncated
    return total


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="The world SAC policy with delayed observations.")
    p.add_argument("--task", required=True, choices=task_table.ids(default_brain="mrnn"))
    p.add_argument("--delays", type=int, nargs="+", default=[0, 1, 2, 3])
    p.add_argument("--episodes", type=int, default=10)
    args = p.parse_args(argv)
    if min(args.delays) < 0 or args.episodes < 1:
        p.error("--delays should be >= 0 and --episodes >= 1")
    task = copac_cpp.make_task(args.task)
    expert = Expert(brains.world_actor(args.task), task.act_dim)
    out = {}
    for d in args.delays:
        returns = [delayed_episode(task, expert, EVAL_SEED_BASE + e, d) for e in range(args.episodes)]
        out[d] = (float(np.mean(returns)), float(np.std(returns)))
        print(
            f"{args.task}: world SAC policy, observation {d} steps late: {out[d][0]:.1f} ± {out[d][1]:.1f}", flush=True
        )
    return out


if __name__ == "__main__":
    main()
