"""run.py resumes after a kill: a run SIGKILLed after a checkpoint and continued with --resume ends
with the summary.json of the uninterrupted run (all but wall_s, the only wall-clock field), for every
method; a directory never mixes two runs; a resume with other options, or a policy state file that
does not fit, is refused naming what differs."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from copac_cpp.experiments import run
from copac_cpp.experiments.run_checkpoint import RunCheckpoint

BASE = ["--task", "Pendulum-v1", "--lesion", "0.5", "--stim-dim", "2", "--eval-episodes", "2", "--seed", "3"]
# MBPO at the sizes of docs/spec.md costs seconds per patient step; the checkpoint is the same at small ones
SMALL_MBPO = [
    *"--mbpo-updates-per-step 2 --mbpo-rollouts-per-step 20 --mbpo-sac-hidden 32 32".split(),
    *"--mbpo-model-hidden 32 32 --mbpo-train-period 100".split(),
]
# wall-clock time is the only field a resumed run cannot reproduce
WALL_CLOCK_FIELDS = ("wall_s",)
# progress.csv also counts the seconds spent fitting f-hat (a resumed agent counts them from 0)
PROGRESS_WALL_CLOCK_FIELDS = ("wall_s", "model_fit_s")


def argv(out, method, episodes, *extra):
    return [
        *BASE,
        "--method",
        method,
        "--episodes",
        str(episodes),
        *(SMALL_MBPO if method == "mbpo" else []),
        *extra,
        "--out",
        str(out),
    ]


def without_wall_clock(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK_FIELDS}


def progress_rows(out: Path) -> list[list[str]]:
    """progress.csv without its wall-clock columns."""
    lines = [line.split(",") for line in (out / "progress.csv").read_text().splitlines()]
    keep = [i for i, name in enumerate(lines[0]) if name not in PROGRESS_WALL_CLOCK_FIELDS]
    return [[row[i] for i in keep] for row in lines]


def test_a_killed_copac_run_resumes_to_the_uninterrupted_summary(tmp_path):
    # 5 episodes: Q calibration (from episode 4 on, after the kill) runs on the restored agent
    extra = ["--calibration-episodes", "1"]
    reference = run.run(run.parse_args(argv(tmp_path / "reference", "copac", 5, *extra)))

    killed = tmp_path / "killed"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    proc = subprocess.Popen(
        [sys.executable, "-m", "copac_cpp.experiments.run", *argv(killed, "copac", 5, *extra)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not (killed / "checkpoint" / "state.json").exists():
            assert proc.poll() is None, f"the run ended before its first checkpoint: {proc.stderr.read()!r}"
            assert time.monotonic() < deadline
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not (killed / "summary.json").exists(), "the kill should land before the run finished"
    reached = json.loads((killed / "checkpoint" / "state.json").read_text())["episode"]
    assert 1 <= reached < 5

    with pytest.raises(ValueError, match="already holds a run"):  # a relaunch without --resume is refused
        run.run(run.parse_args(argv(killed, "copac", 5, *extra)))
    resumed = run.run(run.parse_args(argv(killed, "copac", 5, *extra, "--resume")))
    assert without_wall_clock(resumed) == without_wall_clock(reference)
    on_disk = json.loads((killed / "summary.json").read_text())
    assert without_wall_clock(on_disk) == without_wall_clock(
        json.loads((tmp_path / "reference" / "summary.json").read_text())
    )
    assert progress_rows(killed) == progress_rows(tmp_path / "reference")
    assert not (killed / "checkpoint").exists()
    # --resume of a finished run returns its summary without running again
    assert run.run(run.parse_args(argv(killed, "copac", 5, *extra, "--resume"))) == on_disk


class Killed(Exception):
    pass


@pytest.mark.parametrize("method", [m for m in run.METHODS if m != "copac"])
def test_every_method_resumes_to_the_uninterrupted_summary(tmp_path, monkeypatch, method):
    # the kill stands in as an exception right after the first checkpoint is on disk
    episodes = 2
    reference = run.run(run.parse_args(argv(tmp_path / "reference", method, episodes)))
    save = RunCheckpoint.save

    def save_then_die(self, policy, state):
        save(self, policy, state)
        if state["episode"] == 1:
            raise Killed

    monkeypatch.setattr(RunCheckpoint, "save", save_then_die)
    with pytest.raises(Killed):
        run.run(run.parse_args(argv(tmp_path / "killed", method, episodes)))
    monkeypatch.setattr(RunCheckpoint, "save", save)
    resumed = run.run(run.parse_args(argv(tmp_path / "killed", method, episodes, "--resume")))
    assert without_wall_clock(resumed) == without_wall_clock(reference)
    assert progress_rows(tmp_path / "killed") == progress_rows(tmp_path / "reference")


def interrupted(tmp_path, method, *extra):
    """A run directory whose run stopped after its first checkpoint."""
    out = tmp_path / "killed"
    save = RunCheckpoint.save

    def save_then_die(self, policy, state):
        save(self, policy, state)
        raise Killed

    RunCheckpoint.save = save_then_die
    try:
        with pytest.raises(Killed):
            run.run(run.parse_args(argv(out, method, 3, *extra)))
    finally:
        RunCheckpoint.save = save
    return out


def test_a_resume_with_other_options_names_the_option(tmp_path):
    out = interrupted(tmp_path, "mbpo")
    changed = [a if a != "32" else "16" for a in argv(out, "mbpo", 3, "--resume")]  # other network sizes
    with pytest.raises(ValueError, match=r"--mbpo-sac-hidden: \[32, 32\] in the checkpoint's run, \[16, 16\] now"):
        run.run(run.parse_args(changed))
    with pytest.raises(SystemExit, match="--calibration-fit-period: 1000 in the checkpoint's run, 50 now"):
        run.main(argv(out, "mbpo", 3, "--calibration-fit-period", "50", "--resume"))
    # the checkpoint is still usable with the right options
    assert len(run.run(run.parse_args(argv(out, "mbpo", 3, "--resume")))["eval_returns"]) == 4


def test_a_policy_state_file_that_does_not_fit_is_refused(tmp_path):
    from copac_cpp import _core

    out = interrupted(tmp_path, "sac")
    state_file = next((out / "checkpoint").glob("policy-*.bin"))
    envelope = _core.EnvelopeSettings()
    other = _core.SacStimulationPolicy(3, 2, envelope, _core.SacSettings(hidden=[16, 16], buffer_size=600))
    with pytest.raises(RuntimeError, match="hidden sizes that differ"):
        other.load_state(str(state_file))
    with pytest.raises(RuntimeError, match="stim_dim 2, this policy has 3 and 3"):
        _core.SacStimulationPolicy(3, 3, envelope, _core.SacSettings(buffer_size=600)).load_state(str(state_file))
    args = run.parse_args(argv(out, "copac-no-qupdate", 3))
    agent = run.make_policy(args, *run.world_critics(args), envelope, None)
    with pytest.raises(RuntimeError, match="'SacStimulationPolicy/1', not of a CopAC agent"):
        agent.load_state(str(state_file))
    data = bytearray(state_file.read_bytes())
    data[len(data) // 2] ^= 0xFF
    corrupt = tmp_path / "corrupt.bin"
    corrupt.write_bytes(bytes(data))
    with pytest.raises(RuntimeError, match="checksum mismatch"):
        _core.SacStimulationPolicy(3, 2, envelope, _core.SacSettings(buffer_size=600)).load_state(str(corrupt))
    (tmp_path / "short.bin").write_bytes(bytes(data[:40]))
    with pytest.raises(RuntimeError, match="truncated"):
        _core.SacStimulationPolicy(3, 2, envelope, _core.SacSettings(buffer_size=600)).load_state(
            str(tmp_path / "short.bin")
        )


def test_a_resume_without_a_checkpoint_starts_clean(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "progress.csv").write_text("episode,junk\n0,1\n7,1\n")  # an attempt killed before its first checkpoint
    summary = run.run(run.parse_args(argv(out, "copac-no-qupdate", 2, "--resume")))
    assert [row[0] for row in progress_rows(out)] == ["episode", "0", "1", "2"]
    assert len(summary["eval_returns"]) == 3


def test_a_malformed_checkpoint_state_is_named(tmp_path):
    out = interrupted(tmp_path, "copac-no-qupdate")
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    (out / "checkpoint" / "state.json").write_text(json.dumps(dict(state, eval_means=[0.0] * 9)))
    with pytest.raises(ValueError, match="'eval_means' should hold 2 numbers"):
        run.run(run.parse_args(argv(out, "copac-no-qupdate", 3, "--resume")))
    (out / "checkpoint" / "state.json").write_text(json.dumps(dict(state, policy_file="../../etc/passwd")))
    with pytest.raises(ValueError, match="policy_file"):
        run.run(run.parse_args(argv(out, "copac-no-qupdate", 3, "--resume")))
