"""The oracle bound: the true brain's response network, the bound on the run's episodes, bad input."""

import json

import numpy as np
import pytest

from copac_cpp import _core, brains
from copac_cpp.coprocessor import make_coprocessor_mdp
from copac_cpp.experiments import oracle


def test_response_network_is_the_injured_brain():
    mdp = make_coprocessor_mdp("Reacher-v4", "mlp", lesion=0.5, stim_dim=2, seed=3)
    net = _core.brain_response_network(mdp)
    rng = np.random.default_rng(0)
    obs = mdp.reset(4)
    for _ in range(20):
        stim = rng.uniform(-5, 5, 2)
        predicted = net.forward(np.concatenate([obs, stim])[None].astype(np.float32))[0]
        obs, _, _, _, info = mdp.step(stim)
        np.testing.assert_allclose(info["world_action"], predicted, atol=2e-5)  # Reacher's box is [-1, 1]


def test_oracle_bound_on_the_runs_episodes(tmp_path):
    args = oracle.parse_args(
        [*"--task Pendulum-v1 --lesion 0.5 --eval-episodes 2 --seed 0 --out".split(), str(tmp_path / "bound")]
    )
    summary = oracle.run(args)
    assert json.loads((tmp_path / "bound" / "summary.json").read_text()) == json.loads(json.dumps(summary))
    assert len(summary["oracle_returns"]) == 2
    assert summary["healthy_return"] > summary["injured_return"] + 300
    # seed 0's two stimulated units can undo the lesion (the bound recovers about all of it)
    assert summary["oracle_recovered_fraction"] > 0.8
    again = oracle.run(args)
    assert again["oracle_returns"] == summary["oracle_returns"]  # deterministic


def test_oracle_on_a_python_task(tmp_path):
    args = oracle.parse_args(["--task", "LunarLander-v2", "--eval-episodes", "1", "--out", str(tmp_path / "b")])
    summary = oracle.run(args)
    assert summary["oracle_return"] > summary["injured_return"]


def test_oracle_refuses_bad_input(tmp_path):
    with pytest.raises(ValueError, match="memoryless brain"):
        oracle.run(
            oracle.parse_args(
                [*"--task myoElbowPose1D6MRandom-v0 --eval-episodes 1 --planning --out".split(), str(tmp_path / "rnn")]
            )
        )
    with pytest.raises(ValueError, match=r"lesion should be in \[0, 1\]"):
        oracle.run(oracle.parse_args(["--task", "Pendulum-v1", "--lesion", "2", "--out", str(tmp_path / "x")]))
    q1, q2 = brains.world_critics("Reacher-v4")  # critics of another task
    mdp = make_coprocessor_mdp("Pendulum-v1", "mlp", lesion=0.5, stim_dim=2, seed=0)
    with pytest.raises(ValueError, match="do not fit"):
        oracle.oracle_policy(mdp, q1, q2, 5.0).act(np.zeros(3))


def test_planning_bound_plans_with_the_true_brain_and_simulator(tmp_path):
    args = oracle.parse_args(
        [
            *"--task Pendulum-v1 --eval-episodes 2 --planning --planning-horizon 20".split(),
            *"--planning-population 32 --planning-iterations 3 --out".split(),
            str(tmp_path / "p"),
        ]
    )
    s = oracle.run(args)
    assert s["planning_return"] > s["injured_return"] + 0.8 * (s["healthy_return"] - s["injured_return"])
    with pytest.raises(ValueError, match="horizon should be >= 1, got 0"):
        oracle.run(
            oracle.parse_args(
                [
                    *"--task Pendulum-v1 --eval-episodes 1 --planning --planning-horizon 0 --out".split(),
                    str(tmp_path / "bad"),
                ]
            )
        )
    with pytest.raises(ValueError, match="stepped from Python"):
        oracle.run(
            oracle.parse_args(
                ["--task", "LunarLander-v2", "--eval-episodes", "1", "--planning", "--out", str(tmp_path / "lunar")]
            )
        )


def test_recurrent_oracle_searches_f_from_the_cloned_brain_state():
    """The modular RNN's oracle: CEM on min(Q1, Q2)(s, f(s, c)) with f evaluated from a clone of the
    brain's state reaches a 41 x 41 grid's objective, and deciding leaves the brain as it was."""
    task = "myoElbowPose1D6MRandom-v0"
    q1, q2 = brains.world_critics(task)
    mdp = make_coprocessor_mdp(task, "mrnn", lesion=0.5, stim_dim=2, seed=1)
    policy = _core.greedy_oracle(mdp, q1, q2)
    assert isinstance(policy, _core.RecurrentOraclePolicy)
    axis = np.linspace(-5, 5, 41)
    grid = np.array([(a, b) for a in axis for b in axis])
    rng, obs = np.random.default_rng(0), mdp.reset(7)
    matched, states = 0, 40
    for _ in range(states):
        before = mdp.get_brain_state()
        stim = policy.act(obs)
        np.testing.assert_array_equal(mdp.get_brain_state(), before)
        actions = np.array([mdp.brain_act_from(before, obs, c) for c in grid])  # elbow box [-1, 1]
        x = np.hstack([np.tile(obs, (len(grid), 1)), actions]).astype(np.float32)
        best = np.minimum(q1.forward(x), q2.forward(x)).max()
        matched += policy.last_value >= best - 1e-3
        assert np.all(np.abs(stim) <= 5.0)
        obs, *_ = mdp.step(rng.uniform(-5, 5, 2))
    assert matched >= states - 1
