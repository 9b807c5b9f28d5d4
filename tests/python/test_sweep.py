"""The sweep: resumable after SIGKILL, finished runs skipped, the same results on every backend,
run options taken from run.py's parser, and one oracle job per injury."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from copac_cpp.experiments import config, run, sweep, sweep_plan

GRID = dict(
    tasks=["Pendulum-v1"],
    methods=["copac-no-qupdate", "copac-random"],
    lesions=[0.5, 1.0],
    seeds=[0],
    episodes=2,
    eval_episodes=2,
)


def summaries(root: Path) -> dict:
    """path -> summary without wall_s, for every finished run."""
    out = {}
    for path in sorted(root.glob("runs/**/summary.json")):
        s = json.loads(path.read_text())
        s.pop("wall_s")
        out[str(path.parent.relative_to(root))] = s
    return out


def run_dirs(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.glob("runs/*/*/*/*"))


def test_a_sweep_killed_mid_way_continues_to_the_uninterrupted_result(tmp_path):
    grid = dict(GRID, seeds=[0, 1])  # 8 runs of about 0.2 s each
    reference = tmp_path / "reference"
    assert sweep.run_sweep(dict(grid, out=str(reference)), quiet=True)["ran"] == 8

    killed = tmp_path / "killed"
    argv = [
        sys.executable,
        *"-m copac_cpp.experiments.sweep --tasks Pendulum-v1 --methods copac-no-qupdate copac-random".split(),
        *"--lesions 0.5 1 --seeds 0 1 --episodes 2 --eval-episodes 2 --out".split(),
        str(killed),
    ]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not list(killed.glob("runs/**/summary.json")):
            assert proc.poll() is None and time.monotonic() < deadline, "the sweep ended before its first run"
            time.sleep(0.01)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    finished = summaries(killed)
    assert 1 <= len(finished) < 8, "the kill should land mid-way"
    # nothing half-written is visible: every run directory is a finished one
    assert all((killed / d / "summary.json").exists() for d in run_dirs(killed))

    result = sweep.run_sweep(dict(grid, out=str(killed)), quiet=True)
    assert result["finished_before"] == len(finished) and result["ran"] == 8 - len(finished)
    assert run_dirs(killed) == run_dirs(reference)
    assert summaries(killed) == summaries(reference)
    assert not (killed / sweep.SCRATCH).exists()


class Killed(Exception):
    pass


def test_a_killed_sweeps_unfinished_run_resumes_from_its_checkpoint(tmp_path, monkeypatch):
    from copac_cpp.experiments.run_checkpoint import RunCheckpoint

    grid = dict(GRID, methods=["copac-no-qupdate"], lesions=[0.5], episodes=3)  # one run
    reference = tmp_path / "reference"
    sweep.run_sweep(dict(grid, out=str(reference)), quiet=True)
    save, load = RunCheckpoint.save, RunCheckpoint.load

    def save_then_die(self, policy, state):  # the job dies after its second episode's checkpoint
        save(self, policy, state)
        if state["episode"] == 2:
            raise Killed

    killed = tmp_path / "killed"
    monkeypatch.setattr(RunCheckpoint, "save", save_then_die)
    assert len(sweep.run_sweep(dict(grid, out=str(killed)), quiet=True)["failed"]) == 1
    assert len(list((killed / sweep.RESUMABLE).rglob("checkpoint/state.json"))) == 1
    assert run_dirs(killed) == []
    monkeypatch.setattr(RunCheckpoint, "save", save)
    resumed_from = []

    def recording_load(self, policy, episodes):
        state = load(self, policy, episodes)
        resumed_from.append(state["episode"])
        return state

    monkeypatch.setattr(RunCheckpoint, "load", recording_load)
    assert sweep.run_sweep(dict(grid, out=str(killed)), quiet=True)["ran"] == 1
    assert resumed_from == [2]
    assert summaries(killed) == summaries(reference)
    assert list((killed / sweep.RESUMABLE).rglob("state.json")) == []  # installed, and its partial copy gone


def test_finished_runs_are_skipped_and_a_changed_request_runs_again(tmp_path):
    out = tmp_path / "sweep"
    first = sweep.run_sweep(dict(GRID, out=str(out)), quiet=True)
    assert (first["jobs"], first["ran"]) == (4, 4)
    again = sweep.run_sweep(dict(GRID, out=str(out)), quiet=True)
    assert (again["finished_before"], again["ran"]) == (4, 0)

    one = out / run_dirs(out)[0]
    request = json.loads((one / "request.json").read_text())
    request["args"]["calibration_episodes"] = 99  # as if run.py's default had changed since
    (one / "request.json").write_text(json.dumps(request))
    (out / run_dirs(out)[1] / "summary.json").unlink()  # a directory without a summary is not finished
    third = sweep.run_sweep(dict(GRID, out=str(out)), quiet=True)
    assert (third["finished_before"], third["ran"]) == (2, 2)
    assert len(list((out / sweep.REPLACED).iterdir())) == 2  # both moved aside, not deleted
    assert json.loads((one / "request.json").read_text())["args"]["calibration_episodes"] == 5

    provenance = json.loads((one / "provenance.json").read_text())
    assert provenance["command"].startswith("python -m copac_cpp.experiments.sweep --tasks Pendulum-v1")
    assert provenance["commit"]
    config = (one / "config.yaml").read_text()
    assert f"out: {one}" in config  # where the run is, not the scratch directory it ran in


def test_paths_name_the_grid_point_and_hash_the_other_options(tmp_path):
    jobs, _ = sweep_plan.plan(sweep.complete(dict(GRID, out=str(tmp_path))))
    paths = [j.path for j in jobs]
    assert paths[0].startswith("runs/Pendulum-v1/copac-no-qupdate/lesion0.5/seed0-")
    assert paths[1].startswith("runs/Pendulum-v1/copac-no-qupdate/lesion1/seed0-")
    plain, _ = sweep_plan.plan(sweep.complete(dict(GRID, episodes=25, eval_episodes=10, out=str(tmp_path))))
    assert plain[0].path == "runs/Pendulum-v1/copac-no-qupdate/lesion0.5/seed0"  # run.py's defaults: no hash
    other, _ = sweep_plan.plan(sweep.complete(dict(GRID, learner_seed=3, out=str(tmp_path))))
    assert len({j.path for j in jobs} | {j.path for j in other}) == 8


def test_every_run_option_passes_through_from_runs_parser(tmp_path, monkeypatch):
    sweep_dests = {a.dest for a in sweep.build_parser()._actions}
    # the grid's axes, and --resume, which the sweep decides for each run
    run_dests = {a.dest for a in run.build_parser()._actions} - {
        "help",
        "config",
        "task",
        "method",
        "lesion",
        "seed",
        "out",
        "resume",
    }
    assert run_dests <= sweep_dests

    # an option added to run.py reaches the sweep and each run's argv without a change to the sweep
    original = run.build_parser

    def with_a_new_option():
        p = original()
        p.add_argument("--new-knob", type=float, default=1.0)
        return p

    monkeypatch.setattr(run, "build_parser", with_a_new_option)  # as if declared in run.py: RunConfig has it too
    monkeypatch.setattr(run, "RunConfig", config.config_class(with_a_new_option(), "RunConfig", run.__name__))
    args = sweep.build_parser().parse_args(
        ["--tasks", "Pendulum-v1", "--out", str(tmp_path), "--new-knob", "2.5", "--train-missing"]
    )
    assert args.new_knob == 2.5 and args.train_missing
    jobs, _ = sweep_plan.plan(sweep.complete(args))
    assert " --train-missing --new-knob 2.5" in " ".join(jobs[0].argv)
    assert jobs[0].request["args"]["new_knob"] == 2.5
    with pytest.raises(SystemExit):  # --seed is a run's seed, not an abbreviation of --seeds
        sweep.build_parser().parse_args(["--tasks", "Pendulum-v1", "--out", str(tmp_path), "--seed", "1"])


def test_invalid_grid_points_are_refused_or_left_out(tmp_path):
    grid = dict(tasks=["Pendulum-v1"], methods=["copac-random"], lesions=[0.5, 1.5], seeds=[0], out=str(tmp_path))
    with pytest.raises(ValueError, match=r"(?s)1 runs of the grid are invalid.*--lesion should be in \[0, 1\]"):
        sweep.run_sweep(grid, quiet=True)
    jobs, invalid = sweep_plan.plan(sweep.complete(dict(grid, skip_invalid=True)))
    assert [j.argv[5] for j in jobs] == ["0.5"] and len(invalid) == 1
    with pytest.raises(ValueError, match="unknown sweep options"):
        sweep.run_sweep(dict(grid, episods=3))
    with pytest.raises(ValueError, match="--workers should be >= 1"):
        sweep.run_sweep(dict(grid, workers=0))


def test_one_oracle_job_per_distinct_injury(tmp_path, stand_in_oracle):
    out = tmp_path / "sweep"
    grid = dict(GRID, seeds=[0, 1], oracle=True, out=str(out))
    result = sweep.run_sweep(grid, quiet=True)
    assert result["jobs"] == 8 + 4  # two methods share each (lesion, seed) injury
    oracles = sorted(str(p.relative_to(out)).rsplit("-", 1)[0] for p in out.glob("oracle/*/*/*"))
    assert oracles == [f"oracle/Pendulum-v1/lesion{p}/seed{s}" for p in ("0.5", "1") for s in (0, 1)]
    assert len(stand_in_oracle) == 4
    first = stand_in_oracle[0]
    assert (first.task, first.lesion, first.seed, first.injury_seed, first.stim_seed, first.eval_episodes) == (
        "Pendulum-v1",
        0.5,
        0,
        0,
        0,
        2,
    )
    # learner options do not change the injury: a learner-seed sweep reuses every bound
    again = sweep.run_sweep(dict(grid, learner_seed=7), quiet=True)
    assert again["jobs"] == 12 and again["finished_before"] == 4 and len(stand_in_oracle) == 4
    # another injury seed is another injury
    sweep.run_sweep(dict(grid, injury_seed=5, seeds=[0], lesions=[0.5]), quiet=True)
    assert len(stand_in_oracle) == 5 and stand_in_oracle[-1].injury_seed == 5
    run_args = run.parse_args("--task Pendulum-v1 --lesion 0.5 --seed 0 --out - --episodes 2 --eval-episodes 2".split())
    assert (out / sweep_plan.oracle_path(run_args) / "summary.json").exists()


def test_the_ray_backend_gives_the_local_pools_results(tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (the test extra installs it)")
    pool = sweep.run_sweep(dict(GRID, workers=2, out=str(tmp_path / "pool")), quiet=True)
    ray = sweep.run_sweep(dict(GRID, workers=2, backend="ray", out=str(tmp_path / "ray")), quiet=True)
    assert pool["ran"] == ray["ran"] == 4 and not pool["failed"] and not ray["failed"]
    assert summaries(tmp_path / "ray") == summaries(tmp_path / "pool")


def test_perturbation_levels_are_a_grid_axis_of_distinct_runs_and_oracles(tmp_path, stand_in_oracle):
    out = tmp_path / "sweep"
    grid = dict(GRID, methods=["copac-random"], lesions=[0.5], episodes=1, eval_episodes=1, oracle=True, out=str(out))
    levels = dict(grid, perturb_levels=["gravity=0.6", "none", "gravity=1.4"])
    result = sweep.run_sweep(levels, quiet=True)
    assert result["jobs"] == 3 + 3 and result["ran"] == 6  # each world has its own oracle bound
    by_path = summaries(out)
    base = "runs/Pendulum-v1/copac-random/lesion0.5"
    hashes = {p.rsplit("-", 1)[1] for p in by_path}
    assert len(hashes) == 1  # --perturb is in the path, not the hash
    assert sorted(p.rsplit("-", 1)[0] for p in by_path) == [
        f"{base}/gravity0.6/seed0",
        f"{base}/gravity1.4/seed0",
        f"{base}/seed0",
    ]
    worlds = {p.rsplit("-", 1)[0]: s for p, s in by_path.items()}
    assert worlds[f"{base}/gravity0.6/seed0"]["perturbation"] == {"gravity_scale": 0.6}
    assert worlds[f"{base}/gravity1.4/seed0"]["perturbation"] == {"gravity_scale": 1.4}
    assert worlds[f"{base}/seed0"]["perturbation"] == {}
    assert len({s["healthy_return"] for s in worlds.values()}) == 3  # three worlds, three different patients
    assert sorted(tuple(a.perturb) for a in stand_in_oracle) == [(), ("gravity=0.6",), ("gravity=1.4",)]
    oracles = sorted(str(p.parent.relative_to(out)).rsplit("-", 1)[0] for p in out.glob("oracle/**/summary.json"))
    assert oracles == [f"oracle/Pendulum-v1/lesion0.5/{level}seed0" for level in ("gravity0.6/", "gravity1.4/", "")]
    # the nominal level is the plain sweep's run: a sweep without the axis finds everything finished
    plain = sweep.run_sweep(grid, quiet=True)
    assert plain["jobs"] == 2 and plain["finished_before"] == 2 and plain["ran"] == 0
    # gravity=1 is the nominal world too; two spellings of a level are one run
    again = sweep.run_sweep(dict(levels, perturb_levels=["gravity=1.0", "1", "gravity=0.6"]), quiet=True)
    assert again["jobs"] == 4 and again["finished_before"] == 4


def test_without_the_perturbation_axis_the_layout_is_unchanged(tmp_path):
    plain, _ = sweep_plan.plan(sweep.complete(dict(GRID, episodes=25, eval_episodes=10, out=str(tmp_path))))
    assert [j.path for j in plain] == [
        "runs/Pendulum-v1/copac-no-qupdate/lesion0.5/seed0",
        "runs/Pendulum-v1/copac-no-qupdate/lesion1/seed0",
        "runs/Pendulum-v1/copac-random/lesion0.5/seed0",
        "runs/Pendulum-v1/copac-random/lesion1/seed0",
    ]
    # a --perturb passed through to every run stays one hashed option, as before the axis
    through, _ = sweep_plan.plan(
        sweep.complete(dict(GRID, episodes=25, eval_episodes=10, perturb=["gravity=1.4"], out=str(tmp_path)))
    )
    expected = sweep_plan.short_hash({"perturb": ["gravity=1.4"]})
    assert through[0].path == f"runs/Pendulum-v1/copac-no-qupdate/lesion0.5/seed0-{expected}"


@pytest.mark.parametrize(
    "extra, message",
    [
        (dict(perturb_levels=["gravity=1.4"], perturb=["gravity=0.6"]), "give the levels only"),
        (dict(perturb_levels=["weight=2"]), "NAME=SCALE"),
        (dict(perturb_levels=["gravity=heavy"]), "not a number"),
    ],
)
def test_bad_perturbation_levels_are_named(tmp_path, extra, message):
    with pytest.raises(ValueError, match=message):
        sweep_plan.plan(sweep.complete(dict(GRID, out=str(tmp_path), **extra)))
