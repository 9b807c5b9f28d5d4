"""Sim-to-real perturbations: gravity and observation scale of the online phase's world."""

import numpy as np
import pytest

import copac_cpp
from copac_cpp.experiments import oracle, run


@pytest.mark.parametrize("task_id", ["InvertedDoublePendulum-v4", "LunarLander-v2"])
def test_gravity_and_observation_scale_change_the_world(task_id):
    nominal, heavy, scaled = (copac_cpp.make_task(task_id) for _ in range(3))
    heavy.set_perturbation(gravity_scale=1.3)
    scaled.set_perturbation(obs_scale=2.0)
    a, b, c = nominal.reset(3), heavy.reset(3), scaled.reset(3)
    action = np.full(len(nominal.act_low), 0.1)
    for _ in range(5):
        np.testing.assert_array_equal(c, 2.0 * a)
        a, b, c = nominal.step(action)[0], heavy.step(action)[0], scaled.step(action)[0]
    assert not np.allclose(a, b)  # the heavier world moved differently
    assert heavy.perturbation == dict(gravity_scale=1.3, obs_scale=1.0)


def test_runner_and_oracle_run_in_the_perturbed_world(tmp_path):
    base = ["--task", "Pendulum-v1", "--eval-episodes", "2"]
    nominal = oracle.run(oracle.parse_args([*base, "--out", str(tmp_path / "a")]))
    heavy = oracle.run(oracle.parse_args([*base, "--perturb", "gravity=1.4", "--out", str(tmp_path / "b")]))
    assert heavy["healthy_return"] != nominal["healthy_return"]
    assert heavy["perturbation"] == {"gravity_scale": 1.4}
    summary = run.run(
        run.parse_args(
            [
                *base,
                *"--method copac-no-qupdate --episodes 1 --perturb gravity=1.4 --out".split(),
                str(tmp_path / "run"),
            ]
        )
    )
    assert summary["healthy_return"] == heavy["healthy_return"]


@pytest.mark.parametrize(
    "bad, message",
    [
        ("gravity", "NAME=SCALE"),
        ("mass=2", "NAME=SCALE"),
        ("gravity=x", "not a number"),
        ("gravity=-1", "finite and > 0"),
    ],
)
def test_bad_perturbations_are_named(tmp_path, bad, message):
    with pytest.raises(ValueError, match=message):
        run.run(
            run.parse_args(
                [
                    *"--task Pendulum-v1 --episodes 1 --eval-episodes 1 --perturb".split(),
                    bad,
                    "--out",
                    str(tmp_path / "x"),
                ]
            )
        )
