"""The paper's study in one command: a sweep, then its report.

    python -m copac_cpp.experiments.reproduce --budget smoke|paper --out DIR [--workers 2]
        [--backend local|ray] [--ray-address ADDR] [--estimate-only]

smoke: two tasks (Pendulum, Reacher), two lesions, two seeds, 8 episodes evaluated over 5, every
method of run.METHODS; a few minutes on two cores. paper: the full grid of docs/spec.md §10, every task x
every method x lesions 0, 0.25, 0.5, 0.75, 1 x seeds 0-2, 25 episodes evaluated over 10. Both add
each injury's oracle bound when copac_cpp has the oracle module, leave out the grid points a run
rejects (run.check_args), print the estimated CPU-hours before they start,
and resume: run the same command again after an interruption. The sweep goes to DIR/sweep, the
report to DIR/report.

Each budget then runs its extra sweeps (EXTRA_SWEEPS) into the same directory, so the report draws
them beside the grid. paper: the sim-to-real robustness study at lesion 0.5 (Pendulum gravity
0.6-1.4, LunarLander gravity 0.7-1.3, the MyoSuite tasks' observation scale 0.6-1.4; their
nominal level is the grid's own runs) and the f-hat seed study (one brain, --injury-seed 0
--stim-seed 0, five seeds; --seed also moves the evaluation episodes, which the report says).
smoke: one heavier-gravity level of Pendulum at one lesion, enough for a robustness figure.
The estimate counts every sweep, each job once.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import sys
from pathlib import Path

import copac_cpp
from copac_cpp.experiments import provenance, report, run, sweep
from copac_cpp.experiments.sweep_backends import BACKENDS
from copac_cpp.experiments.sweep_plan import KIND_MODULES, plan
from copac_cpp.tasks import MYOSUITE_TASK_IDS

BUDGETS = {
    "smoke": dict(tasks=["Pendulum-v1", "Reacher-v4"], lesions=[0.25, 0.75], seeds=[0, 1], episodes=8, eval_episodes=5),
    "paper": dict(tasks=None, lesions=[0.0, 0.25, 0.5, 0.75, 1.0], seeds=[0, 1, 2], episodes=25, eval_episodes=10),
}

# A budget's sweeps after its grid: (name, what differs from the grid). Their runs share the
# grid's options (episodes, evaluation episodes, oracle) unless they set them.
EXTRA_SWEEPS = {
    "smoke": [
        (
            "robustness: Pendulum gravity",
            dict(
                tasks=["Pendulum-v1"],
                methods=["copac", "copac-random"],
                lesions=[0.75],
                perturb_levels=["none", "gravity=1.4"],
            ),
        ),
    ],
    "paper": [
        (
            "robustness: Pendulum gravity +-40%",
            dict(
                tasks=["Pendulum-v1"],
                lesions=[0.5],
                perturb_levels=["gravity=0.6", "gravity=0.8", "none", "gravity=1.2", "gravity=1.4"],
            ),
        ),
        (
            "robustness: LunarLander gravity +-30%",
            dict(
                tasks=["LunarLander-v2"],
                lesions=[0.5],
                perturb_levels=["gravity=0.7", "gravity=0.85", "none", "gravity=1.15", "gravity=1.3"],
            ),
        ),
        (
            "robustness: MyoSuite observation scale +-40%",
            dict(
                tasks=list(MYOSUITE_TASK_IDS),
                lesions=[0.5],
                perturb_levels=["obs_scale=0.6", "obs_scale=0.8", "none", "obs_scale=1.2", "obs_scale=1.4"],
            ),
        ),
        (
            "f-hat seed study: one brain, five learner seeds",
            dict(
                methods=["copac", "copac-no-qupdate"], lesions=[0.5], seeds=[0, 1, 2, 3, 4], injury_seed=0, stim_seed=0
            ),
        ),
    ],
}


def _read_timings(path: Path) -> dict[tuple[str, str], tuple[float, float, float]]:
    """run_timings.tsv: one row per task and method (setup_s, episode_s, episode_growth_s; the last
    column, 25_episodes_s, is what they give for 25 episodes, for a reader)."""
    lines = path.read_text().splitlines()[1:]
    return {(t, m): (float(s), float(a), float(b)) for t, m, s, a, b, _ in (line.split("\t") for line in lines)}


# run_timings.tsv: CPU seconds of one run on this machine (2 cores, AMD EPYC), by task and method,
# as (setup, a, b): setup (brains, critics, the healthy and injured evaluations, the episode-0
# evaluation) and
# episode e's cost a + b * e (one patient episode and 10 evaluation episodes; b is f-hat's
# retraining on a growing data set). A 25-episode run costs setup + 25 a + 325 b. Measured with
# `python -m copac_cpp.experiments.sweep --tasks <all seven> --lesions 0.5 --seeds 0 --episodes 10
# --eval-episodes 10` on one worker (commit e5e523c; sac and LunarLander's copac at 67619fa,
# once they existed; a negative setup from the fit is set to 0), the machine shared
# with other jobs (load 5-8 on 2 cores, so CPU time, not wall time): each job's CPU time, split
# by progress.csv's episode times; a, b a least-squares line through episodes 5-10 (Q
# calibration starts after episode 3). Against the README's 25-episode runs this is within about
# 30%. Only lesion 0.5 was timed: other lesions change the cost (an inverted double pendulum that
# falls early ends its episodes early; at lesion 0 it does not), so this is an estimate.
TIMINGS: dict[tuple[str, str], tuple[float, float, float]] = _read_timings(Path(__file__).with_name("run_timings.tsv"))


def budget_config(budget: str, out: Path, workers: int, backend: str, ray_address: str | None) -> dict:
    grid = dict(BUDGETS[budget])
    grid["tasks"] = grid["tasks"] or list(copac_cpp.task_ids())
    return dict(
        grid,
        methods=list(run.METHODS),
        out=str(out / "sweep"),
        workers=workers,
        backend=backend,
        ray_address=ray_address,
        oracle=importlib.util.find_spec(KIND_MODULES["oracle"]) is not None,
        skip_invalid=True,
    )


def budget_sweeps(budget: str, out: Path, workers: int, backend: str, ray_address: str | None) -> list[tuple]:
    """(name, sweep config) of the budget's grid, then of each of its extra sweeps, into one directory."""
    grid = budget_config(budget, out, workers, backend, ray_address)
    sweeps = [("the grid", grid)]
    for name, changes in EXTRA_SWEEPS[budget]:
        extra = dict(grid, **changes)
        extra["tasks"] = [t for t in extra["tasks"] if t in grid["tasks"]]  # tasks this copac_cpp has
        if extra["tasks"]:
            sweeps.append((name, extra))
    return sweeps


def run_cost(task: str, method: str, episodes: int) -> float | None:
    if (task, method) not in TIMINGS:
        return None
    setup, a, b = TIMINGS[(task, method)]
    return setup + a * episodes + b * episodes * (episodes + 1) / 2


def job_cpu_seconds(job_dir: Path) -> float | None:
    """A finished job's CPU seconds (its wall seconds where an older sweep did not record CPU time)."""
    try:
        origin = json.loads((job_dir / "provenance.json").read_text())
        return float(origin.get("job_cpu_s", origin["job_wall_s"]))
    except (OSError, ValueError, KeyError):
        return None


def estimate(configs) -> dict:
    """CPU-seconds of the jobs not yet finished of one sweep config or a list of them (into one
    directory; a job two sweeps share counts once): the mean of the finished runs of the same
    task and method where there are some, else TIMINGS; jobs with neither are counted apart."""
    configs = [configs] if isinstance(configs, dict) else list(configs)
    config = configs[0]
    root = Path(config["out"])
    jobs, seen = [], set()
    for c in configs:
        for job in plan(sweep.complete(c))[0]:
            if job.path not in seen:
                seen.add(job.path)
                jobs.append((job, c["episodes"]))
    done = [j for j, _ in jobs if sweep.is_finished(root, j)]
    measured: dict[tuple[str, str], list[float]] = {}
    for job in done:
        seconds = job_cpu_seconds(root / job.path)
        if job.kind == "run" and seconds is not None:
            measured.setdefault((job.request["args"]["task"], job.request["args"]["method"]), []).append(seconds)
    seconds, unknown, per_method = 0.0, {}, {}
    finished = {j.path for j in done}
    for job, episodes in jobs:
        if job.path in finished:
            continue
        if job.kind != "run":
            unknown[job.kind] = unknown.get(job.kind, 0) + 1
            continue
        task, method = job.request["args"]["task"], job.request["args"]["method"]
        if (task, method) in measured:
            cost = statistics.mean(measured[(task, method)])
        else:
            cost = run_cost(task, method, episodes)
        if cost is None:
            unknown[method] = unknown.get(method, 0) + 1
            continue
        seconds += cost
        per_method[method] = per_method.get(method, 0.0) + cost
    return dict(jobs=len(jobs), finished=len(done), cpu_s=seconds, per_method_s=per_method, unknown=unknown)


def describe(budget: str, e: dict, workers: int) -> str:
    lines = [
        f"{budget} budget: {e['jobs']} jobs, {e['finished']} finished; the rest is estimated at "
        f"{e['cpu_s'] / 3600:.2f} CPU-hours ({e['cpu_s'] / 60:.1f} CPU-minutes; about "
        f"{e['cpu_s'] / 3600 / max(1, workers):.2f} h on {workers} worker{'s' if workers > 1 else ''})"
    ]
    for method, s in sorted(e["per_method_s"].items(), key=lambda kv: -kv[1]):
        lines.append(f"  {method}: {s / 3600:.2f} CPU-hours")
    if e["unknown"]:
        lines.append("  not estimated (no timing yet): " + ", ".join(f"{k} {n} jobs" for k, n in e["unknown"].items()))
    return "\n".join(lines)


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", choices=tuple(BUDGETS), required=True)
    p.add_argument("--out", required=True, help="the study's directory (DIR/sweep, DIR/report)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="jobs at a time (default: every core)")
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--ray-address", default=None)
    p.add_argument("--estimate-only", action="store_true", help="print the estimate and stop")
    args = p.parse_args(argv)
    out = Path(args.out)
    sweeps = budget_sweeps(args.budget, out, args.workers, args.backend, args.ray_address)
    configs = [config for _, config in sweeps]
    print(f"{args.budget} budget's sweeps: " + "; ".join(name for name, _ in sweeps), flush=True)
    print(describe(args.budget, estimate(configs), args.workers), flush=True)
    if not configs[0]["oracle"]:
        print("no oracle bound: this copac_cpp has no copac_cpp.experiments.oracle", flush=True)
    if args.estimate_only:
        return
    failed = []
    for name, config in sweeps:
        print(f"{args.budget} budget: {name}", flush=True)
        failed += sweep.run_sweep(config)["failed"]
    report_dir = out / "report"
    index = report.build_report(
        out / "sweep", report_dir, provenance.command(report.MODULE, [str(out / "sweep"), "--out", str(report_dir)])
    )
    print(f"report: {index}")
    if failed:
        print(f"{len(failed)} jobs failed (DIR/sweep/failures.json); run the command again to retry them")
        sys.exit(1)


if __name__ == "__main__":
    main()
