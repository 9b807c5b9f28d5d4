"""Our task step against Gymnasium 0.29.1's on the same machine, in one run.

For each task, times N random-action steps (resets included) through three doors:
Gymnasium's own env (``gymnasium.make(id)``, the peer), our C++ task called from Python
(``copac_cpp.make_task(id)``), and our Gymnasium env (``gymnasium.make("copac/" + id)``).
Prints the median over repetitions and the ratios against the peer.

    .venv/bin/python bench/task_step_vs_gymnasium.py [--steps 20000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import gymnasium
import numpy as np

import copac_cpp

TASKS = ["Pendulum-v1", "InvertedDoublePendulum-v4", "Reacher-v4", "Swimmer-v4"]


def time_env(env, actions) -> float:
    env.reset(seed=0)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


def time_task(task, actions) -> float:
    task.reset(0)
    episode = 0
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = task.step(action)
        if terminated or truncated:
            episode += 1
            task.reset(episode)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(
        f"{'task':28s} {'gymnasium us/step':>18s} {'copac task':>11s} {'ratio':>7s} "
        f"{'copac env':>10s} {'ratio':>7s}"
    )
    for task_id in TASKS:
        peer = gymnasium.make(task_id)
        ours_task = copac_cpp.make_task(task_id)
        ours_env = gymnasium.make(f"copac/{task_id}")
        rng = np.random.default_rng(0)
        low, high = peer.action_space.low, peer.action_space.high
        actions32 = rng.uniform(low, high, size=(args.steps, len(low))).astype(np.float32)
        actions64 = actions32.astype(np.float64)
        runs = {"peer": [], "task": [], "env": []}
        for _ in range(args.repeats):  # interleaved, so drifts in machine speed hit all three
            runs["peer"].append(time_env(peer, actions32))
            runs["task"].append(time_task(ours_task, actions64))
            runs["env"].append(time_env(ours_env, actions32))
        us = {k: statistics.median(v) / args.steps * 1e6 for k, v in runs.items()}
        print(
            f"{task_id:28s} {us['peer']:18.2f} {us['task']:11.2f} {us['peer'] / us['task']:6.1f}x "
            f"{us['env']:10.2f} {us['peer'] / us['env']:6.1f}x"
        )


if __name__ == "__main__":
    main()
