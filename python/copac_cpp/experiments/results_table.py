"""The README's table of online runs, from run directories laid out as ROOT/TASK/METHOD/seedS.

    python -m copac_cpp.experiments.results_table ROOT [--episodes 0 5 10 25]

Per task: the healthy and injured lines of each seed, then per method and seed the evaluation
return at the chosen episodes, the recovered fraction (R - R_injured) / (R_healthy - R_injured)
at the second and last of them, the mean training return and the wall time; and per method a
row of the means over seeds (its recovered fraction is that of the mean returns against the
mean lines).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

METHOD_ORDER = ["copac", "copac-no-qupdate", "copac-random", "inverse"]


def load(root: Path) -> dict:
    runs = {}
    for path in sorted(root.glob("*/*/seed*/summary.json")):
        s = json.loads(path.read_text())
        runs.setdefault(path.parts[-4], {}).setdefault(path.parts[-3], {})[int(path.parts[-2][4:])] = s
    return runs


def method_key(name: str):
    return (METHOD_ORDER.index(name) if name in METHOD_ORDER else len(METHOD_ORDER), name)


def table(task: str, methods: dict, episodes: list[int]) -> str:
    seeds = sorted({seed for runs in methods.values() for seed in runs})
    some = {seed: next(runs[seed] for runs in methods.values() if seed in runs) for seed in seeds}
    healthy = {seed: some[seed]["healthy_return"] for seed in seeds}
    injured = {seed: some[seed]["injured_return"] for seed in seeds}
    early, last = episodes[1] if len(episodes) > 1 else episodes[0], episodes[-1]
    lines = [
        f"{task}: healthy (p = 0, no stimulation) "
        + " / ".join(f"{healthy[s]:.1f}" for s in seeds)
        + ", injured (no stimulation) "
        + " / ".join(f"{injured[s]:.1f}" for s in seeds)
        + " for seeds "
        + " / ".join(str(s) for s in seeds)
        + ".",
        "",
    ]
    lines.append(
        "| method | seed | "
        + " | ".join(f"ep {e}" for e in episodes)
        + f" | recovered ep {early} | recovered ep {last} | mean train | wall s |"
    )
    lines.append("|---" * (len(episodes) + 6) + "|")

    def fraction(r, h, i):
        return (r - i) / (h - i) if h != i else float("nan")

    for method in sorted(methods, key=method_key):
        runs = methods[method]
        for seed in sorted(runs):
            s = runs[seed]
            e = s["eval_returns"]
            lines.append(
                f"| {method} | {seed} | "
                + " | ".join(f"{e[k]:.1f}" for k in episodes)
                + f" | {fraction(e[early], healthy[seed], injured[seed]):.2f}"
                f" | {fraction(e[last], healthy[seed], injured[seed]):.2f}"
                f" | {statistics.mean(s['train_returns']):.1f} | {s['wall_s']:.1f} |"
            )
        if len(runs) > 1:
            mean = {k: statistics.mean(runs[s]["eval_returns"][k] for s in runs) for k in episodes}
            h = statistics.mean(healthy[s] for s in runs)
            i = statistics.mean(injured[s] for s in runs)
            train = statistics.mean(statistics.mean(runs[s]["train_returns"]) for s in runs)
            lines.append(
                f"| **{method}** | mean | "
                + " | ".join(f"{mean[k]:.1f}" for k in episodes)
                + f" | {fraction(mean[early], h, i):.2f} | {fraction(mean[last], h, i):.2f}"
                f" | {train:.1f} | |"
            )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root")
    parser.add_argument("--episodes", type=int, nargs="+", default=[0, 5, 10, 25])
    args = parser.parse_args(argv)
    for task, methods in load(Path(args.root)).items():
        print(table(task, methods, args.episodes))
        print()


if __name__ == "__main__":
    main()
