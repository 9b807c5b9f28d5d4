"""reproduce: the budgets' grids, and the CPU-hour estimate printed before a sweep starts."""

import json

import pytest

import copac_cpp
from copac_cpp.experiments import reproduce, run, sweep
from copac_cpp.experiments.report_claims import runnable_tasks
from copac_cpp.experiments.sweep_plan import plan
from copac_cpp.tasks import MYOSUITE_TASK_IDS


def test_the_paper_budget_is_the_full_grid_and_prints_its_estimate(tmp_path, capsys):
    reproduce.main(["--budget", "paper", "--out", str(tmp_path), "--workers", "2", "--estimate-only"])
    printed = capsys.readouterr().out
    config = reproduce.budget_config("paper", tmp_path, 2, "local", None)
    assert config["tasks"] == list(copac_cpp.task_ids()) and len(config["tasks"]) == 7
    assert config["methods"] == list(run.METHODS)
    assert (config["lesions"], config["seeds"], config["episodes"], config["eval_episodes"]) == (
        [0.0, 0.25, 0.5, 0.75, 1.0],
        [0, 1, 2],
        25,
        10,
    )
    runs = sum(15 * len(runnable_tasks(m)) for m in run.METHODS)
    jobs, _ = plan(sweep.complete(config))
    assert sum(j.kind == "run" for j in jobs) == runs
    every = reproduce.estimate([c for _, c in reproduce.budget_sweeps("paper", tmp_path, 2, "local", None)])
    assert every["jobs"] > len(jobs)  # the grid and the extra sweeps (robustness, f-hat seeds)
    assert f"paper budget: {every['jobs']} jobs, 0 finished" in printed and "CPU-hours" in printed
    assert not (tmp_path / "sweep").exists()  # --estimate-only starts nothing

    e = reproduce.estimate(config)
    known = sum(
        15 * reproduce.run_cost(t, m, 25) for m in run.METHODS for t in runnable_tasks(m) if (t, m) in reproduce.TIMINGS
    )
    assert e["cpu_s"] == pytest.approx(known) and e["cpu_s"] > 3600  # hours, not seconds
    missing = {m for m in run.METHODS for t in runnable_tasks(m) if (t, m) not in reproduce.TIMINGS}
    assert set(e["unknown"]) - {"oracle"} == missing


def test_the_estimate_uses_the_sweeps_finished_runs(tmp_path):
    config = dict(
        tasks=["Pendulum-v1"],
        methods=["copac-random"],
        lesions=[0.5],
        seeds=[0],
        episodes=2,
        eval_episodes=2,
        out=str(tmp_path / "sweep"),
        skip_invalid=True,
    )
    sweep.run_sweep(config, quiet=True)
    origin = json.loads(next((tmp_path / "sweep").glob("runs/**/provenance.json")).read_text())
    e = reproduce.estimate(dict(config, seeds=[0, 1, 2]))
    assert (e["jobs"], e["finished"]) == (3, 1)
    assert e["cpu_s"] == pytest.approx(2 * origin["job_cpu_s"])  # not the table's 25-episode cost


def test_the_paper_budget_adds_the_robustness_and_seed_studies_to_its_estimate(tmp_path):
    sweeps = dict(reproduce.budget_sweeps("paper", tmp_path, 2, "local", None))
    grid = sweeps.pop("the grid")
    assert len(sweeps) == 4 and all(c["out"] == grid["out"] for c in sweeps.values())  # one directory, one report
    levels = {tuple(c["tasks"]): c["perturb_levels"] for c in sweeps.values() if c.get("perturb_levels")}
    assert levels[("Pendulum-v1",)] == ["gravity=0.6", "gravity=0.8", "none", "gravity=1.2", "gravity=1.4"]
    assert levels[("LunarLander-v2",)][0] == "gravity=0.7" and levels[("LunarLander-v2",)][-1] == "gravity=1.3"
    assert levels[tuple(MYOSUITE_TASK_IDS)][0] == "obs_scale=0.6"
    seed_study = next(c for c in sweeps.values() if c.get("injury_seed") is not None)
    assert (seed_study["seeds"], seed_study["injury_seed"], seed_study["stim_seed"]) == ([0, 1, 2, 3, 4], 0, 0)
    # every job once: a robustness sweep's nominal level is the grid's own run
    all_paths = {j.path for c in [grid, *sweeps.values()] for j in plan(sweep.complete(c))[0]}
    together, alone = reproduce.estimate([grid, *sweeps.values()]), reproduce.estimate(grid)
    assert together["jobs"] == len(all_paths) < sum(len(plan(sweep.complete(c))[0]) for c in [grid, *sweeps.values()])
    assert together["cpu_s"] > alone["cpu_s"] * 1.1
    pendulum = sweeps["robustness: Pendulum gravity +-40%"]
    nominal = sweep.complete(dict(pendulum, perturb_levels=["none"]))
    grid_paths = {j.path for j in plan(sweep.complete(grid))[0]}
    assert all(j.path in grid_paths for j in plan(nominal)[0])
