"""A train_sac run's learning curve as a markdown table: per window of env steps, the mean
training-episode return (progress.csv) and the mean of the deterministic evaluations in that
window (evaluations.csv, written with --eval-every), with their best.

    python -m copac_cpp.experiments.learning_curve runs/world-myo/myoHandReachFixed-v0/seed0 \
        --window 100000
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path


def windows(rows: list[dict], field: str, width: int) -> dict[int, list[float]]:
    """Values of `field` by window index (window k holds steps in (k * width, (k + 1) * width])."""
    out: dict[int, list[float]] = {}
    for row in rows:
        out.setdefault((int(row["step"]) - 1) // width, []).append(float(row[field]))
    return out


def table(run: Path, width: int) -> str:
    with open(run / "progress.csv", newline="") as f:
        train = windows(list(csv.DictReader(f)), "episode_return", width)
    evaluations = run / "evaluations.csv"
    evals: dict[int, list[float]] = {}
    if evaluations.exists():
        with open(evaluations, newline="") as f:
            evals = windows(list(csv.DictReader(f)), "eval_return_mean", width)
    lines = [
        "| env steps | training episodes | mean training return | evaluations | mean | best |",
        "|---|---|---|---|---|---|",
    ]
    for k in sorted(train):
        returns, points = train[k], evals.get(k, [])
        mean_eval = f"{sum(points) / len(points):.1f}" if points else ""
        best_eval = f"{max(points):.1f}" if points else ""
        lines.append(
            f"| {k * width // 1000}k-{(k + 1) * width // 1000}k | {len(returns)} | "
            f"{sum(returns) / len(returns):.1f} | {len(points)} | {mean_eval} | {best_eval} |"
        )
    return "\n".join(lines)


def main(argv=None) -> str:
    p = argparse.ArgumentParser(description="A train_sac run's learning curve as a markdown table.")
    p.add_argument("run", type=Path, help="the train_sac --out directory")
    p.add_argument("--window", type=int, default=100_000, help="env steps per row")
    args = p.parse_args(argv)
    if args.window <= 0:
        p.error("--window should be positive")
    text = table(args.run, args.window)
    print(text)
    return text


if __name__ == "__main__":
    main()
