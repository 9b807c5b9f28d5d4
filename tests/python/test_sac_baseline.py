"""The SAC coprocessor baseline (docs/spec.md §9): SAC acting directly on M-bar's stimulation box."""

import json

import numpy as np
import pytest

import copac_cpp
from copac_cpp import _core
from copac_cpp.coprocessor import make_coprocessor_mdp
from copac_cpp.experiments import run


def pendulum_mdp(seed: int):
    return make_coprocessor_mdp("Pendulum-v1", "mlp", 0.5, 2, seed, envelope=_core.EnvelopeSettings())


def sac_args(tmp_path, name, *extra):
    return run.parse_args(
        [*"--task Pendulum-v1 --method sac --episodes 2 --eval-episodes 2 --out".split(), str(tmp_path / name), *extra]
    )


def test_sac_on_mbar_recovers_most_of_the_pendulum_deficit_within_twelve_episodes():
    # Learning test with a small budget (12 x 200 real steps, SB3's 256-256 SAC). With injury
    # seed 0, learner seeds 0-6 all start at -970..-1580 (the injured brain without stimulation:
    # about -1100, healthy about -140) and all reach -130..-300 at one of the evaluations after
    # episodes 10-12; SAC's evaluation return is not monotone (seed 1: -295, -156, -690), hence
    # the best of the three. Injury seed 2 is harder: SAC stays near the injured line for 20 episodes.
    train, test = pendulum_mdp(0), pendulum_mdp(0)
    envelope = _core.EnvelopeSettings()
    zero = _core.ZeroStimulation(3, 2)
    first = 1_000_000
    healthy = _core.evaluate(make_coprocessor_mdp("Pendulum-v1", "mlp", 0.0, 2, 0), zero, 5, first)[0]
    injured = _core.evaluate(test, zero, 5, first)[0]
    assert injured < healthy - 600  # the lesion hurts
    policy = _core.SacStimulationPolicy(3, 2, envelope, _core.SacSettings(buffer_size=2400, seed=0))
    before = _core.evaluate(test, policy, 5, first)[0]
    late = []
    for episode in range(1, 13):
        _core.run_episode(train, policy, episode, True)
        if episode >= 10:
            late.append(_core.evaluate(test, policy, 5, first)[0])
    recovered = lambda r: (r - injured) / (healthy - injured)  # noqa: E731
    assert recovered(before) < 0.3, (before, injured, healthy)  # an untrained SAC does not already help
    assert recovered(max(late)) > 0.7, (late, before, injured, healthy)
    assert policy.counters["updates"] == 2400 - 100


def test_runner_sac_is_deterministic_under_a_seed_on_one_or_two_threads(tmp_path):
    a = run.run(sac_args(tmp_path, "a", "--seed", "1"))
    b = run.run(sac_args(tmp_path, "b", "--seed", "1", "--threads", "2"))
    c = run.run(sac_args(tmp_path, "c", "--seed", "2", "--episodes", "1"))
    on_disk = [json.loads((tmp_path / d / "summary.json").read_text()) for d in ("a", "b")]
    for s in (a, b, c, *on_disk):
        assert s.pop("wall_s") > 0
    assert a == b and on_disk[0] == on_disk[1]
    assert a["train_returns"][0] != c["train_returns"][0]


def test_runner_records_sacs_settings(tmp_path):
    run.run(sac_args(tmp_path, "cfg"))
    config = (tmp_path / "cfg" / "config.yaml").read_text()
    for line in (
        "buffer_size: 400",
        "learning_starts: 100",
        "batch_size: 256",
        "lr: 0.0003",
        "tau: 0.005",
        "gamma: 0.99",
        "gradient_steps: 1",
        "target_entropy: -act_dim",
    ):
        assert line in config, line


def test_python_stepped_episodes_equal_the_cpp_ones():
    # the LunarLander path (episodes stepped from Python) hands SAC the same transitions as C++
    results = []
    for episode in (run.python_episode, _core.run_episode):
        mdp, test = pendulum_mdp(3), pendulum_mdp(3)
        policy = _core.SacStimulationPolicy(
            3, 2, _core.EnvelopeSettings(), _core.SacSettings(hidden=[32, 32], batch_size=32, seed=5)
        )
        train = [episode(mdp, policy, e, True)["return"] for e in range(2)]
        results.append((train, _core.evaluate(test, policy, 2, 7)[0], policy.counters["updates"]))
    assert results[0] == results[1]


def test_runner_sac_on_lunarlander(tmp_path):
    args = run.parse_args(
        [*"--task LunarLander-v2 --method sac --episodes 2 --eval-episodes 1 --out".split(), str(tmp_path / "ll")]
    )
    summary = run.run(args)
    assert len(summary["eval_returns"]) == 3 and summary["env_steps"] > 0
    assert summary["envelope_events"] == 0  # SAC's stimulation is inside the box by construction


def test_sac_policy_rejects_bad_input():
    envelope = _core.EnvelopeSettings()
    with pytest.raises(ValueError, match="stim_dim should be >= 1, got 0"):
        copac_cpp.SacStimulationPolicy(3, 0, envelope, _core.SacSettings())
    with pytest.raises(ValueError, match="batch_size"):
        _core.SacSettings(batch_size=0)
    policy = copac_cpp.SacStimulationPolicy(3, 2, envelope, _core.SacSettings(hidden=[8], seed=0))
    obs = np.zeros(3)
    with pytest.raises(ValueError, match="next_obs.size should be 3, got 2"):
        policy.observe(obs, np.zeros(2), np.zeros(1), 0.0, np.zeros(2), False, False, 1)
    with pytest.raises(RuntimeError, match="non-finite reward"):
        policy.observe(obs, np.zeros(2), np.zeros(1), float("nan"), obs, False, False, 1)
    assert policy.counters["real_steps"] == 0
    stim = policy.act(obs, training=True)
    assert stim.shape == (2,) and np.all(np.abs(stim) <= envelope.amplitude)
    with pytest.raises(ValueError, match="unknown task"):
        run.run(run.parse_args(["--task", "Hopper-v4", "--method", "sac", "--out", "/tmp/never"]))
