"""Records a task's observations to a CSV for examples/firmware_loop.cc's --stream: one reset,
then steps with uniform random actions at 0.3 of the action box (resetting at episode ends).

    python examples/record_stream.py --task myoHandReachFixed-v0 --steps 500 --out hand.csv
"""
import argparse

import numpy as np

import copac_cpp


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", required=True)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True)
    args = p.parse_args()
    if args.steps < 1:
        raise SystemExit("record_stream: --steps should be >= 1")
    task = copac_cpp.make_task(args.task)
    rng = np.random.default_rng(args.seed)
    obs = task.reset(seed=args.seed)
    rows = []
    for t in range(args.steps):
        rows.append(np.asarray(obs, dtype=float))
        action = 0.3 * rng.uniform(task.act_low, task.act_high)
        obs, _, terminated, truncated, _ = task.step(action)
        if terminated or truncated:
            obs = task.reset(seed=args.seed + t + 1)
    np.savetxt(args.out, np.array(rows), delimiter=",", fmt="%.9g")
    print(f"{args.task}: {len(rows)} observations of {len(rows[0])} values -> {args.out}")


if __name__ == "__main__":
    main()
