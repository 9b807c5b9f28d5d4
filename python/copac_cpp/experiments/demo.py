"""The README's main job, until the CopAC demo lands: SAC learns Pendulum-v1 in C++, then the
packaged healthy brain is injured and rolled out without stimulation, next to a random policy
on every task.

    python -m copac_cpp.experiments.demo [--steps 10000] [--episodes 5] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import copac_cpp
from copac_cpp.experiments.injury_table import unstimulated_returns


def random_returns(task_id: str, episodes: int, seed: int) -> tuple[list[float], float]:
    """Returns of uniformly random actions, and environment steps per second."""
    task = copac_cpp.make_task(task_id)
    rng = np.random.default_rng(seed)
    returns, steps, start = [], 0, time.perf_counter()
    for episode in range(episodes):
        task.reset(seed + episode)
        total, done = 0.0, False
        while not done:
            _, reward, terminated, truncated, _ = task.step(rng.uniform(task.act_low, task.act_high))
            total += reward
            steps += 1
            done = terminated or truncated
        returns.append(total)
    return returns, steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000)
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    settings = copac_cpp.SacSettings(hidden=[64, 64], batch_size=100, seed=args.seed)
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", settings)
    start = time.perf_counter()
    trainer.run(args.steps)
    wall = time.perf_counter() - start
    returns = trainer.evaluate(copac_cpp.make_task("Pendulum-v1"), 10, args.seed + 1)
    print(f"SAC on Pendulum-v1, {args.steps} steps in {wall:.2f} s: "
          f"evaluation return {np.mean(returns):.1f} ± {np.std(returns):.1f}\n")

    print("Pendulum-v1's packaged healthy MLP brain, lesioned, without stimulation:")
    for lesion in (0.0, 0.25, 0.5, 0.75, 1.0):
        mdp = copac_cpp.coprocessor.make_coprocessor_mdp("Pendulum-v1", "mlp", lesion, 2, args.seed)
        r = unstimulated_returns(mdp, args.episodes)
        print(f"  lesion {lesion:4.2f}: return {np.mean(r):8.1f} ± {np.std(r):6.1f}")

    print(f"\n{'task':28s} {'random-policy return':>24s} {'steps/s':>10s}")
    for task_id in copac_cpp.task_ids():
        r, rate = random_returns(task_id, args.episodes, args.seed)
        print(f"{task_id:28s} {np.mean(r):12.1f} ± {np.std(r):8.1f}  {rate:10.0f}")


if __name__ == "__main__":
    main()
