"""The closed-loop table of f-hat's two fitters (Adam, Levenberg-Marquardt): CopAC runs of each,
read from their run directories.

    python -m copac_cpp.experiments.fitter_closed_loop --runs DIR [--episodes 0 5 25]

Every directory under DIR holding a run's config.yaml and progress.csv (of `run`, finished or
not) gives one row: task, fitter, seed, the healthy and injured lines (summary.json; blank until the run
ends), the evaluation return at the chosen episodes (blank where
the run has not got there), the episodes it ran, the seconds spent fitting f-hat and the fits
Ceres ended without converging (both from progress.csv's last row: the fits of the online
episodes, without the final fit after them), and the run's wall time. Then per task and fitter
the means over seeds, and the command of each run (the main options, and the others where they
differ from `run`'s defaults). progress.csv's eval_mean is summary.json's eval_returns, episode by episode.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
from pathlib import Path

import yaml

from copac_cpp.experiments import run as run_module

FITTER_ORDER = ("adam", "lm")
# config.yaml records these resolved; they are left out of a run's command when they equal --seed
SEED_OPTIONS = ("injury_seed", "stim_seed", "learner_seed")
# named in every run's command, defaults or not, so that the table's conditions read off it
ALWAYS_NAMED = ("task", "method", "lesion", "stim_dim", "episodes", "eval_episodes", "seed", "fitter", "out")


def load_run(path: Path) -> dict:
    """One run directory as a dict: its config and progress rows, and whether it finished."""
    config = yaml.safe_load((path / "config.yaml").read_text())
    if not isinstance(config, dict) or "task" not in config:
        raise ValueError(f"{path / 'config.yaml'}: not the config.yaml of a run (no task)")
    with open(path / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "eval_mean" not in rows[0]:
        raise ValueError(f"{path / 'progress.csv'}: no rows with eval_mean")
    summary = json.loads((path / "summary.json").read_text()) if (path / "summary.json").is_file() else None
    return dict(path=path, config=config, rows=rows, summary=summary)


def find_runs(root: Path) -> list[dict]:
    if not root.is_dir():
        raise ValueError(f"--runs {root}: no such directory")
    runs = [load_run(p.parent) for p in sorted(root.rglob("config.yaml")) if (p.parent / "progress.csv").is_file()]
    if not runs:
        raise ValueError(f"--runs {root}: no run directory (config.yaml and progress.csv) under it")
    return runs


def fitter_of(run: dict) -> str:
    return run["config"].get("fitter", "adam")


def run_key(run: dict):
    fitter = fitter_of(run)
    return (
        run["config"]["task"],
        FITTER_ORDER.index(fitter) if fitter in FITTER_ORDER else len(FITTER_ORDER),
        fitter,
        run["config"]["seed"],
    )


def eval_at(run: dict, episode: int) -> float | None:
    for row in run["rows"]:
        if int(row["episode"]) == episode:
            return float(row["eval_mean"])
    return None


def last(run: dict, field: str) -> float | None:
    value = run["rows"][-1].get(field)
    return float(value) if value not in (None, "") else None


def wall_s(run: dict) -> float:
    return run["summary"]["wall_s"] if run["summary"] else float(run["rows"][-1]["wall_s"])


def command(run: dict) -> str:
    """`run`'s command line for this directory: ALWAYS_NAMED and the options that differ from the defaults."""
    config, parts = run["config"], ["python -m copac_cpp.experiments.run"]
    for action in run_module.build_parser()._actions:
        dest = action.dest
        if not action.option_strings or dest in ("help", "config", "resume") or dest not in config:
            continue
        value = config[dest]
        if dest in SEED_OPTIONS and value == config.get("seed"):
            continue
        if dest == "brain" and value == run_module.default_brain(argparse.Namespace(brain=None, task=config["task"])):
            continue
        if value == action.default and dest not in ALWAYS_NAMED:
            continue
        flag = action.option_strings[-1]
        if isinstance(action, argparse._StoreTrueAction):
            parts.append(flag)
        elif isinstance(value, list):
            parts.append(" ".join([flag, *map(str, value)]) if value else flag)
        else:
            parts.append(f"{flag} {value}")
    return " ".join(parts)


def fmt(value: float | None, digits: int = 1) -> str:
    return "" if value is None else f"{value:.{digits}f}"


def table(runs: list[dict], episodes: list[int]) -> str:
    runs = sorted(runs, key=run_key)
    head = [
        "task",
        "fitter",
        "seed",
        "healthy",
        "injured",
        *(f"eval ep {e}" for e in episodes),
        "episodes run",
        "fit s",
        "fits not converged",
        "run wall s",
    ]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for r in runs:
        not_converged = last(r, "model_fits_not_converged")
        ran = int(r["rows"][-1]["episode"])
        lines.append(
            "| "
            + " | ".join(
                [
                    r["config"]["task"],
                    fitter_of(r),
                    str(r["config"]["seed"]),
                    *(
                        fmt(r["summary"].get(line)) if r["summary"] else ""
                        for line in ("healthy_return", "injured_return")
                    ),
                    *(fmt(eval_at(r, e)) for e in episodes),
                    f"{ran}" + ("" if r["summary"] else " (unfinished)"),
                    fmt(last(r, "model_fit_s")),
                    "" if not_converged is None else str(int(not_converged)),
                    fmt(wall_s(r)),
                ]
            )
            + " |"
        )
    groups: dict = {}
    for r in runs:
        groups.setdefault((r["config"]["task"], fitter_of(r)), []).append(r)
    lines += [
        "",
        "| task | fitter | seeds | "
        + " | ".join(f"mean eval ep {e}" for e in episodes)
        + " | mean fit s | mean run wall s |",
        "|---" * (len(episodes) + 5) + "|",
    ]
    for (task, fitter), group in groups.items():
        means = []
        for e in episodes:  # over the runs that got to episode e
            values = [v for v in (eval_at(r, e) for r in group) if v is not None]
            means.append(f"{statistics.mean(values):.1f} (n={len(values)})" if values else "")
        fits = [last(r, "model_fit_s") for r in group]
        lines.append(
            f"| {task} | {fitter} | {' '.join(str(r['config']['seed']) for r in group)} | "
            + " | ".join(means)
            + f" | {fmt(statistics.mean(fits)) if None not in fits else ''}"
            f" | {fmt(statistics.mean(wall_s(r) for r in group))} |"
        )
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", required=True, help="directory holding run directories (any depth)")
    parser.add_argument("--episodes", type=int, nargs="+", default=[0, 5, 25], help="evaluation columns")
    args = parser.parse_args(argv)
    try:
        runs = find_runs(Path(args.runs))
    except (ValueError, OSError, yaml.YAMLError, json.JSONDecodeError) as e:
        raise SystemExit(f"fitter_closed_loop: error: {e}") from None
    print(table(runs, args.episodes))
    print(
        f"\n`python -m copac_cpp.experiments.fitter_closed_loop --runs {args.runs} --episodes "
        f"{' '.join(map(str, args.episodes))}`; the runs:\n"
    )
    print("```")
    for r in sorted(runs, key=run_key):
        print(command(r))
    print("```")


if __name__ == "__main__":
    main()
