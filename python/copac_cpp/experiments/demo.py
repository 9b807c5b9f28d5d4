"""The README's main job, until the CopAC demo lands: every task rolled out with a random
policy, reporting episode returns and simulation speed.

    python -m copac_cpp.experiments.demo [--episodes N] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import copac_cpp


def rollout_returns(task_id: str, episodes: int, seed: int) -> tuple[list[float], float]:
    """Returns of uniformly random actions, and environment steps per second."""
    task = copac_cpp.make_task(task_id)
    rng = np.random.default_rng(seed)
    returns, steps, start = [], 0, time.perf_counter()
    for episode in range(episodes):
        task.reset(seed + episode)
        total, done = 0.0, False
        while not done:
            action = rng.uniform(task.act_low, task.act_high)
            _, reward, terminated, truncated, _ = task.step(action)
            total += reward
            steps += 1
            done = terminated or truncated
        returns.append(total)
    return returns, steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"{'task':28s} {'random-policy return':>24s} {'steps/s':>10s}")
    for task_id in copac_cpp.task_ids():
        returns, rate = rollout_returns(task_id, args.episodes, args.seed)
        print(f"{task_id:28s} {np.mean(returns):12.1f} ± {np.std(returns):8.1f}  {rate:10.0f}")


if __name__ == "__main__":
    main()
