"""The task seen late (copac_cpp.delayed_observations): the agent's view at every step is the
observation of `delay` steps ago and the actions since, the same rows delayed_inputs computes
from the episode afterwards, and the actions reach the task unchanged."""

import numpy as np
import pytest

import copac_cpp
from copac_cpp.delayed_observations import DelayedObservations, delayed_inputs


@pytest.mark.parametrize("delay", [0, 1, 2, 3])
def test_the_view_is_the_late_observation_and_the_actions_in_flight(delay):
    task = copac_cpp.make_task("Pendulum-v1")  # a box of [-2, 2]: the actions are kept in [-1, 1]
    seen, twin = DelayedObservations(task, delay), copac_cpp.make_task("Pendulum-v1")
    rng = np.random.default_rng(delay)
    views, own = [seen.reset(5)], [twin.reset(5)]
    assert seen.obs_dim == task.obs_dim + delay * task.act_dim == len(views[0])
    for _ in range(8):
        action = rng.uniform(-2, 2, 1)
        views.append(seen.step(action)[0])
        own.append(twin.step(action)[0])  # the task's own episode: same actions, same states
    np.testing.assert_array_equal(np.array(seen.observations), np.array(own))
    np.testing.assert_allclose(np.array(seen.actions), np.array(seen.actions).clip(-1, 1))
    rows = delayed_inputs(np.array(seen.observations), np.array(seen.actions), delay)
    np.testing.assert_allclose(np.array(views), rows[: len(views)])
    np.testing.assert_array_equal(views[-1][: task.obs_dim], own[max(8 - delay, 0)])
    if delay:
        np.testing.assert_allclose(views[-1][task.obs_dim :], np.concatenate(seen.actions[8 - delay :]))
        np.testing.assert_array_equal(views[0][task.obs_dim :], np.zeros(delay))  # before the episode


def test_a_negative_delay_is_refused():
    with pytest.raises(ValueError, match="delay"):
        DelayedObservations(copac_cpp.make_task("Pendulum-v1"), -1)


def test_the_action_rate_cost_comes_off_the_reward_from_the_second_step():
    seen = DelayedObservations(copac_cpp.make_task("Pendulum-v1"), 1, rate_cost=2.0)
    twin = copac_cpp.make_task("Pendulum-v1")
    seen.reset(1), twin.reset(1)
    for t, action in enumerate([0.5, -1.5, -1.5]):  # [-1, 1] units: 0.25, -0.75, -0.75
        reward = seen.step(np.array([action]))[1]
        own = twin.step(np.array([action]))[1]
        cost = [0.0, 2.0 * 1.0**2, 0.0][t]  # none before a previous action; then (0.25 - -0.75)^2
        assert reward == pytest.approx(own - cost)
    for bad in (
        {"delay": 0, "rate_cost": 1.0},
        {"delay": 1, "rate_cost": -1.0},
        {"delay": 1, "rate_cost": float("nan")},
    ):
        with pytest.raises(ValueError, match="action-rate cost"):
            DelayedObservations(copac_cpp.make_task("Pendulum-v1"), **bad)
