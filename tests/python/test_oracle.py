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
    args = oracle.parse_args(["--task", "Pendulum-v1", "--lesion", "0.5", "--eval-episodes", "2", "--seed", "0",
                              "--out", str(tmp_path / "bound")])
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


def test_oracle_refuses_a_recurrent_brain_and_bad_input(tmp_path):
    with pytest.raises(ValueError, match="internal state"):
        oracle.run(oracle.parse_args(["--task", "myoElbowPose1D6MRandom-v0", "--eval-episodes", "1",
                                      "--out", str(tmp_path / "rnn")]))
    with pytest.raises(ValueError, match=r"lesion should be in \[0, 1\]"):
        oracle.run(oracle.parse_args(["--task", "Pendulum-v1", "--lesion", "2", "--out", str(tmp_path / "x")]))
    q1, q2 = brains.world_critics("Reacher-v4")  # critics of another task
    mdp = make_coprocessor_mdp("Pendulum-v1", "mlp", lesion=0.5, stim_dim=2, seed=0)
    with pytest.raises(ValueError, match="do not fit"):
        oracle.oracle_policy(mdp, q1, q2, 5.0).act(np.zeros(3))


def test_planning_bound_plans_with_the_true_brain_and_simulator(tmp_path):
    args = oracle.parse_args(["--task", "Pendulum-v1", "--eval-episodes", "2", "--planning", "--planning-horizon", "20",
                              "--planning-population", "32", "--planning-iterations", "3", "--out", str(tmp_path / "p")])
    s = oracle.run(args)
    assert s["planning_return"] > s["injured_return"] + 0.8 * (s["healthy_return"] - s["injured_return"])
    with pytest.raises(ValueError, match="horizon should be >= 1, got 0"):
        oracle.run(oracle.parse_args(["--task", "Pendulum-v1", "--eval-episodes", "1", "--planning",
                                      "--planning-horizon", "0", "--out", str(tmp_path / "bad")]))
    with pytest.raises(ValueError, match="stepped from Python"):
        oracle.run(oracle.parse_args(["--task", "LunarLander-v2", "--eval-episodes", "1", "--planning",
                                      "--out", str(tmp_path / "lunar")]))
