"""Per-run tables of online runs: every summary.json below ROOT, grouped by task, method and seed.

    python -m copac_cpp.experiments.results_table ROOT [--episodes 0 5 10 25] [--paired METHOD]

ROOT is any tree of run directories: ROOT/TASK/METHOD/seedS, or a sweep's ROOT/runs/TASK/METHOD/
lesionP/seedS (a sweep's oracle runs are left out; the task and method come from each summary).
Per task and lesion: the healthy and injured lines of each seed, then per method and seed the
evaluation return at the chosen episodes, the recovered fraction (R - R_injured) / (R_healthy -
R_injured) at the second and last of them, the first episode whose evaluation recovered 80% of
the deficit, the mean training return and the wall time; and per method a row of the means over
seeds (its recovered fraction is that of the mean returns against the mean lines; its episodes to
80% the median over seeds, a seed that never got there counting as beyond the budget).

A run made with options that change CopAC's f-hat or its collection (docs/spec.md §11.8) is its
own row group, its method named with them: ``copac +action +recorded noise 0.3``. Where ROOT also
holds the oracle bound of a run's injury (a sweep's ``--oracle``; matched by task, lesion, injury
seed, stimulation channels and the healthy and injured returns), the table adds the bound's
recovered fraction and each recovered fraction's share of it ("–" where the bound recovers less
than 0.1 of the deficit: stimulation cannot help that injury).

``--paired METHOD`` (a row group's name, e.g. ``"copac +action"``) adds, per table and pooled
over the tables, every other row group's recovered fraction minus METHOD's on the same injury
seeds at the chosen episodes: per seed, then mean ± standard error over the pairs.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import yaml

from copac_cpp.experiments.report_stats import episodes_to

METHOD_ORDER = ["copac", "copac-no-qupdate", "copac-random", "inverse"]
CALIBRATING_METHODS = ("copac", "copac-offline")  # the methods whose critic Q calibration updates
# a bound that recovers less of the deficit than this leaves no share of it to speak of ("–")
MIN_BOUND = 0.1


def label(summary: dict) -> str:
    """The method, with the f-hat and collection options it ran with (docs/spec.md §11.8)."""
    name = summary["method"]
    if summary.get("model_previous_action"):
        name += " +action"
    if summary.get("model_recorded"):
        name += " +recorded"
    if summary.get("collection_noise"):
        name += f" noise {summary['collection_noise']:g}"
    first = summary.get("calibration_first_episode", 4)  # docs/spec.md §7's default
    if summary["method"] in CALIBRATING_METHODS and first != 4:
        name += f" Q from ep {first}"
    return name


def placement(summary: dict, run_dir: Path) -> str | None:
    """A modular RNN's electrode placement and channels ("bryan, 16 channels"), from the summary or,
    for a run made before summaries held it, its config.yaml; None for an MLP brain."""
    if summary.get("brain") != "mrnn":
        return None
    electrodes = summary.get("electrodes")
    if electrodes is None and (run_dir / "config.yaml").exists():
        electrodes = yaml.safe_load((run_dir / "config.yaml").read_text()).get("electrodes")
    return f"{electrodes}, {summary['stim_dim']} channels"


def patient(summary: dict) -> tuple:
    """What identifies an injury, its electrodes and its evaluation episodes, in a run's and an
    oracle's summary (an oracle's summary names its placement)."""
    keys = ("task", "lesion", "injury_seed", "stim_dim", "healthy_return", "injured_return", "placement")
    return tuple(summary.get(k) for k in keys)


def load(root: Path) -> tuple[dict, dict]:
    """({table label: {method: {seed: summary}}}, {patient: oracle summary}); a table per task,
    lesion and electrode placement, its label naming the lesion and the placement where the task
    has several."""
    runs, oracles = {}, {}
    for path in sorted(root.rglob("summary.json")):
        s = json.loads(path.read_text())
        s["placement"] = placement(s, path.parent)
        if "oracle_return" in s:
            oracles[patient(s)] = s
        if "method" not in s or "eval_returns" not in s:
            continue  # an oracle bound's summary
        runs.setdefault((s["task"], s["lesion"], s["placement"]), {}).setdefault(label(s), {})[s["seed"]] = s
    variants = {}
    for task, lesion, where in runs:
        variants.setdefault(task, set()).add((lesion, where))
    tables = {}
    for (task, lesion, where), methods in runs.items():
        several = len(variants[task]) > 1
        name = task + (f", lesion {lesion}" if several else "") + (f", electrodes {where}" if several and where else "")
        tables[name] = methods
    return tables, oracles


def method_key(name: str):
    return (METHOD_ORDER.index(name) if name in METHOD_ORDER else len(METHOD_ORDER), name)


def shown(episode: int | None) -> str:
    return "never" if episode is None else str(episode)


def median_to_80(episodes, budget: int) -> str:
    """The median over seeds, a seed that never reached 80% counting as beyond the budget."""
    ranked = sorted(budget + 1 if e is None else e for e in episodes)
    m = statistics.median(ranked)
    return f"> {budget}" if m > budget else f"{m:g}"


def fraction(r: float, h: float, i: float) -> float:
    """The recovered fraction (r - i) / (h - i) of a return r between injured i and healthy h."""
    return (r - i) / (h - i) if h != i else float("nan")


def table(task: str, methods: dict, episodes: list[int], oracles: dict | None = None) -> str:
    seeds = sorted({seed for runs in methods.values() for seed in runs})
    some = {seed: next(runs[seed] for runs in methods.values() if seed in runs) for seed in seeds}
    healthy = {seed: some[seed]["healthy_return"] for seed in seeds}
    injured = {seed: some[seed]["injured_return"] for seed in seeds}
    early, last = episodes[1] if len(episodes) > 1 else episodes[0], episodes[-1]
    oracles = oracles or {}
    bound = {seed: oracles[patient(some[seed])]["oracle_return"] for seed in seeds if patient(some[seed]) in oracles}
    with_bound = len(bound) == len(seeds)  # a share of the bound only where every injury has one
    lines = [
        f"{task}: healthy (p = 0, no stimulation) "
        + " / ".join(f"{healthy[s]:.1f}" for s in seeds)
        + ", injured (no stimulation) "
        + " / ".join(f"{injured[s]:.1f}" for s in seeds)
        + " for seeds "
        + " / ".join(str(s) for s in seeds)
        + "."
        + (" Oracle bound (recovered fraction): " if with_bound else "")
        + " / ".join(f"{fraction(bound[s], healthy[s], injured[s]):.2f}" for s in seeds if with_bound)
        + ("." if with_bound else ""),
        "",
    ]
    extra = f" of bound ep {early} | of bound ep {last} |" if with_bound else ""
    lines.append(
        "| method | seed | "
        + " | ".join(f"ep {e}" for e in episodes)
        + f" | recovered ep {early} | recovered ep {last} |{extra} ep to 80% | mean train | wall s |"
    )
    lines.append("|---" * (len(episodes) + 7 + 2 * with_bound) + "|")

    def shares(returns, h: float, i: float, b: float) -> str:
        """share of the bound at the early and last episodes |, or nothing without a bound."""
        if not with_bound:
            return ""
        if fraction(b, h, i) < MIN_BOUND:
            return " – | – |"
        return "".join(f" {fraction(returns[k], h, i) / fraction(b, h, i):.2f} |" for k in (early, last))

    for method in sorted(methods, key=method_key):
        runs = methods[method]
        to_80 = {
            seed: episodes_to([fraction(r, healthy[seed], injured[seed]) for r in runs[seed]["eval_returns"]])
            for seed in runs
        }
        budget = max(len(runs[seed]["eval_returns"]) - 1 for seed in runs)
        for seed in sorted(runs):
            s = runs[seed]
            e = s["eval_returns"]
            lines.append(
                f"| {method} | {seed} | "
                + " | ".join(f"{e[k]:.1f}" for k in episodes)
                + f" | {fraction(e[early], healthy[seed], injured[seed]):.2f}"
                f" | {fraction(e[last], healthy[seed], injured[seed]):.2f} |"
                + shares(e, healthy[seed], injured[seed], bound.get(seed, 0.0))
                + f" {shown(to_80[seed])} | {statistics.mean(s['train_returns']):.1f} | {s['wall_s']:.1f} |"
            )
        if len(runs) > 1:
            mean = {k: statistics.mean(runs[s]["eval_returns"][k] for s in runs) for k in episodes}
            h = statistics.mean(healthy[s] for s in runs)
            i = statistics.mean(injured[s] for s in runs)
            train = statistics.mean(statistics.mean(runs[s]["train_returns"]) for s in runs)
            b = statistics.mean(bound[s] for s in runs) if with_bound else 0.0
            lines.append(
                f"| **{method}** | mean | "
                + " | ".join(f"{mean[k]:.1f}" for k in episodes)
                + f" | {fraction(mean[early], h, i):.2f} | {fraction(mean[last], h, i):.2f} |"
                + shares(mean, h, i, b)
                + f" {median_to_80(to_80.values(), budget)} | {train:.1f} | |"
            )
    return "\n".join(lines)


def paired_differences(methods: dict, base: str, episodes: list[int]) -> dict:
    """{other row group: {episode: [(seed, its recovered fraction minus base's)]}} over the seeds
    both have; empty without base."""
    reference = methods.get(base, {})
    out = {}
    for other, runs in methods.items():
        seeds = sorted(set(runs) & set(reference))
        if other == base or not seeds:
            continue
        out[other] = {}
        for k in episodes:
            for seed in seeds:
                a, b = runs[seed], reference[seed]
                h, i = b["healthy_return"], b["injured_return"]
                d = fraction(a["eval_returns"][k], h, i) - fraction(b["eval_returns"][k], h, i)
                out[other].setdefault(k, []).append((seed, d))
    return out


def paired_lines(differences: dict, base: str, per_seed: bool) -> list[str]:
    lines = []
    for other in sorted(differences, key=method_key):
        for k, pairs in differences[other].items():
            d = [x for _, x in pairs]
            se = statistics.stdev(d) / len(d) ** 0.5 if len(d) > 1 else float("nan")
            seeds = " (" + " / ".join(f"{x:+.2f}" for x in d) + ")" if per_seed else ""
            lines.append(f"- {other} minus {base}, ep {k}: {statistics.mean(d):+.2f} ± {se:.2f} over {len(d)}{seeds}")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root")
    parser.add_argument("--episodes", type=int, nargs="+", default=[0, 5, 10, 25])
    parser.add_argument("--paired", metavar="METHOD", help="recovered fractions paired by seed against this row group")
    args = parser.parse_args(argv)
    tables, oracles = load(Path(args.root))
    pooled = {}
    for task, methods in tables.items():
        print(table(task, methods, args.episodes, oracles))
        print()
        if args.paired:
            differences = paired_differences(methods, args.paired, args.episodes)
            print("\n".join([f"Paired by injury seed ({task}):", *paired_lines(differences, args.paired, True)]))
            print()
            for other, by_episode in differences.items():
                for k, pairs in by_episode.items():
                    pooled.setdefault(other, {}).setdefault(k, []).extend(pairs)
    if args.paired and len(tables) > 1:
        print("\n".join(["Paired, pooled over the tables:", *paired_lines(pooled, args.paired, False)]))


if __name__ == "__main__":
    main()
