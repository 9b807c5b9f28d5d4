"""fitter_closed_loop: the table of Adam and LM runs from their directories (fake run directories
written the way run.py writes them)."""

import csv
import json

import pytest
import yaml

from copac_cpp.experiments import fitter_closed_loop, run

ELBOW = "myoElbowPose1D6MRandom-v0"


def fake_run(path, task, fitter, seed, evals, fit_s, not_converged, finished=True, **options):
    """A run directory: config.yaml as run.py records it, one progress row per evaluation."""
    path.mkdir(parents=True)
    config = dict(
        task=task,
        method="copac",
        lesion=0.5,
        stim_dim=2,
        episodes=25,
        eval_episodes=10,
        seed=seed,
        injury_seed=seed,
        stim_seed=seed,
        learner_seed=seed,
        fitter=fitter,
        electrodes="icml",
        brain="mrnn" if task == ELBOW else "mlp",
        out=str(path),
        settings={"model": {"fitter": fitter}},
    )
    config.update(options)
    (path / "config.yaml").write_text(yaml.safe_dump(config))
    with open(path / "progress.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=run.PROGRESS_FIELDS)
        writer.writeheader()
        for episode, value in enumerate(evals):
            done = episode / (len(evals) - 1)
            writer.writerow(
                dict(
                    episode=episode,
                    train_return="",
                    eval_mean=value,
                    eval_std=1.0,
                    env_steps=0,
                    wall_s=10.0 * episode,
                    envelope_events=0,
                    model_steps=0,
                    dropped_nonfinite=0,
                    model_fits_not_converged=round(not_converged * done),
                    search_not_converged=0,
                    model_fit_s=fit_s * done,
                )
            )
    if finished:
        (path / "summary.json").write_text(
            json.dumps(dict(eval_returns=evals, wall_s=123.4, healthy_return=280.0, injured_return=-5.0 - seed))
        )


def evals(at5, at25):
    out = [-1000.0 + e for e in range(26)]
    out[5], out[25] = at5, at25
    return out


@pytest.fixture
def runs(tmp_path):
    root = tmp_path / "runs"
    fake_run(root / "elbow/lm/seed1", ELBOW, "lm", 1, evals(51.0, 61.0), 300.0, 7, stim_dim=16, electrodes="bryan")
    fake_run(root / "elbow/adam/seed0", ELBOW, "adam", 0, evals(10.0, 30.0), 4.0, 0, stim_dim=16, electrodes="bryan")
    fake_run(root / "elbow/adam/seed1", ELBOW, "adam", 1, evals(20.0, 50.0), 6.0, 0, stim_dim=16, electrodes="bryan")
    # killed after episode 7: no episode 25, no summary
    fake_run(
        root / "elbow/lm/seed0",
        ELBOW,
        "lm",
        0,
        evals(41.0, 0.0)[:8],
        100.0,
        2,
        finished=False,
        stim_dim=16,
        electrodes="bryan",
    )
    return root


def test_rows_read_each_episode_and_the_last_counters(runs, capsys):
    fitter_closed_loop.main(["--runs", str(runs)])
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith(f"| {ELBOW} |")]
    # adam before lm, seeds in order; healthy, injured, episode 0 / 5 / 25, episodes run, fit s,
    # not converged, wall
    assert rows[0] == f"| {ELBOW} | adam | 0 | 280.0 | -5.0 | -1000.0 | 10.0 | 30.0 | 25 | 4.0 | 0 | 123.4 |"
    assert rows[1] == f"| {ELBOW} | adam | 1 | 280.0 | -6.0 | -1000.0 | 20.0 | 50.0 | 25 | 6.0 | 0 | 123.4 |"
    # the unfinished run: blank where it has not got to, its last row's counters and wall time
    assert rows[2] == f"| {ELBOW} | lm | 0 |  |  | -1000.0 | 41.0 |  | 7 (unfinished) | 100.0 | 2 | 70.0 |"
    assert rows[3] == f"| {ELBOW} | lm | 1 | 280.0 | -6.0 | -1000.0 | 51.0 | 61.0 | 25 | 300.0 | 7 | 123.4 |"
    # means over the runs that got to each episode
    assert f"| {ELBOW} | adam | 0 1 | -1000.0 (n=2) | 15.0 (n=2) | 40.0 (n=2) | 5.0 | 123.4 |" in out
    assert f"| {ELBOW} | lm | 0 1 | -1000.0 (n=2) | 46.0 (n=2) | 61.0 (n=1) | 200.0 | 96.7 |" in out


def test_commands_name_the_options_that_differ_from_the_defaults(runs, capsys):
    fitter_closed_loop.main(["--runs", str(runs), "--episodes", "5"])
    commands = [line for line in capsys.readouterr().out.splitlines() if line.startswith("python -m")]
    assert len(commands) == 4
    lm1 = commands[3]
    assert lm1.startswith(f"python -m copac_cpp.experiments.run --task {ELBOW} ")
    # the main options always, defaults or not; the others where they differ from the defaults
    for part in (
        "--method copac",
        "--lesion 0.5",
        "--stim-dim 16",
        "--episodes 25",
        "--eval-episodes 10",
        "--seed 1",
        "--fitter lm",
        "--electrodes bryan",
        f"--out {runs}/elbow/lm/seed1",
    ):
        assert part in lm1
    assert "--fitter adam" in commands[0] and "--seed 0" in commands[0]
    # seeds that follow --seed, the task's own brain and other defaults are left out
    for part in ("--injury-seed", "--brain", "--search", "--calibration-episodes", "--resume", "--config"):
        assert part not in lm1


def test_a_directory_without_runs_is_a_named_error(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(SystemExit, match="no run directory"):
        fitter_closed_loop.main(["--runs", str(tmp_path / "empty")])
    with pytest.raises(SystemExit, match="no such directory"):
        fitter_closed_loop.main(["--runs", str(tmp_path / "missing")])
