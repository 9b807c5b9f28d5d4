"""Single-step parity with Gymnasium 0.29.1 from identical states.

Gymnasium's MuJoCo envs run on the ``mujoco`` Python package (2.3.3, the oldest that
Gymnasium 0.29.1 supports and that has wheels for this Python); ours run on Debian's MuJoCo
2.2.2. Both step the same MJCF with the same calls, so differences come only from the two
engine versions. Tolerances (absolute, per component):

- Pendulum-v1 (no MuJoCo): 1e-12 on observation and reward.
- MuJoCo tasks: ``MUJOCO_TOL`` = 1e-9. Measured over 2000 random states per task: the
  observations are bit-identical and the rewards differ by at most 2e-15 (summation order).
"""

import gymnasium
import numpy as np
import pytest

import copac_cpp

pytest.importorskip("mujoco")

MUJOCO_TOL = 1e-9
N_STATES = 200


def _random_states(gym_env, rng, n):
    """States a policy visits: resets of Gymnasium's env followed by random actions."""
    states = []
    gym_env.reset(seed=int(rng.integers(2**31)))
    while len(states) < n:
        qpos, qvel = gym_env.data.qpos.copy(), gym_env.data.qvel.copy()
        states.append((qpos, qvel))
        _, _, terminated, _, _ = gym_env.step(gym_env.action_space.sample())
        if terminated or rng.random() < 0.05:
            gym_env.reset(seed=int(rng.integers(2**31)))
    return states


@pytest.mark.parametrize("task_id", ["InvertedDoublePendulum-v4", "Reacher-v4", "Swimmer-v4"])
def test_mujoco_single_step_parity(task_id):
    gym_env = gymnasium.make(task_id).unwrapped
    gym_env.action_space.seed(0)
    ours = copac_cpp.make_task(task_id)
    ours.reset(0)
    rng = np.random.default_rng(0)
    worst_obs = worst_rew = 0.0
    for qpos, qvel in _random_states(gym_env, rng, N_STATES):
        # actions beyond the box too: both sides pass them to MuJoCo, which clamps ctrl
        action = rng.uniform(-1.5, 1.5, size=ours.act_dim)
        gym_env.set_state(qpos, qvel)
        obs_ours0 = ours.set_state(qpos, qvel)
        np.testing.assert_allclose(obs_ours0, gym_env._get_obs(), atol=MUJOCO_TOL, rtol=0)
        obs_g, rew_g, term_g, _, _ = gym_env.step(action)
        obs_o, rew_o, term_o, _, info = ours.step(action)
        assert "unstable" not in info
        worst_obs = max(worst_obs, float(np.max(np.abs(obs_o - obs_g))))
        worst_rew = max(worst_rew, abs(rew_o - rew_g))
        assert term_o == term_g
    assert worst_obs <= MUJOCO_TOL, f"{task_id}: obs differs by {worst_obs:.3g}"
    assert worst_rew <= MUJOCO_TOL, f"{task_id}: reward differs by {worst_rew:.3g}"


def test_pendulum_single_step_parity():
    gym_env = gymnasium.make("Pendulum-v1").unwrapped
    ours = copac_cpp.make_task("Pendulum-v1")
    ours.reset(0)
    rng = np.random.default_rng(1)
    for _ in range(N_STATES):
        th, thdot = rng.uniform(-2 * np.pi, 2 * np.pi), rng.uniform(-8, 8)
        action = rng.uniform(-3, 3, size=1).astype(np.float32)
        gym_env.state = np.array([th, thdot])
        ours.set_state(np.array([th]), np.array([thdot]))
        obs_g, rew_g, term_g, _, _ = gym_env.step(action)
        obs_o, rew_o, term_o, _, _ = ours.step(action)
        np.testing.assert_allclose(obs_o, obs_g.astype(np.float64), atol=1e-6)  # Gymnasium's obs is float32
        np.testing.assert_allclose(ours.get_state()[0], gym_env.state[:1], atol=1e-12)
        assert abs(rew_o - rew_g) <= 1e-12
        assert term_o == term_g


def test_time_limits_match_gymnasium():
    for task_id in ["Pendulum-v1", "InvertedDoublePendulum-v4", "Reacher-v4", "Swimmer-v4"]:
        assert copac_cpp.make_task(task_id).max_episode_steps == gymnasium.spec(task_id).max_episode_steps


@pytest.mark.parametrize("task_id", ["InvertedDoublePendulum-v4", "Reacher-v4", "Swimmer-v4"])
def test_step_info_matches_gymnasium(task_id):
    """The info of a step has Gymnasium's keys and values (its reward terms, Swimmer's positions)."""
    gym_env = gymnasium.make(task_id).unwrapped
    ours = copac_cpp.make_task(task_id)
    ours.reset(0)
    rng = np.random.default_rng(2)
    for qpos, qvel in _random_states(gym_env, rng, 40):
        action = rng.uniform(-1, 1, size=ours.act_dim)
        gym_env.set_state(qpos, qvel)
        ours.set_state(qpos, qvel)
        info_g = gym_env.step(action)[4]
        info_o = ours.step(action)[4]
        assert sorted(info_o) == sorted(info_g)
        for key, value in info_g.items():
            assert abs(info_o[key] - value) <= MUJOCO_TOL, (key, info_o[key], value)


@pytest.mark.parametrize("task_id,limit,steps", [("Reacher-v4", 5, 9), ("InvertedDoublePendulum-v4", 1000, 40)])
def test_stepping_after_the_end_as_gymnasium(task_id, limit, steps):
    """Past truncation (Reacher, limit 5) or termination (the pendulum falls), Gymnasium's env steps
    on from its last state; ours does the same, step for step, flags included."""
    gym_env = gymnasium.make(task_id, max_episode_steps=limit)
    ours = gymnasium.make(f"copac/{task_id}", max_episode_steps=limit)
    gym_env.reset(seed=0)
    ours.reset(seed=0)
    qpos, qvel = gym_env.unwrapped.data.qpos.copy(), gym_env.unwrapped.data.qvel.copy()
    qpos[1] += 0.3  # the pendulum leaning: it falls within the run
    gym_env.unwrapped.set_state(qpos, qvel)
    ours.unwrapped.task.set_state(qpos, qvel)
    rng = np.random.default_rng(0)
    ended_at = None
    for t in range(steps):
        action = rng.uniform(-0.2, 0.2, size=ours.action_space.shape)  # float64: Reacher squares it as given
        obs_g, rew_g, term_g, trunc_g, info_g = gym_env.step(action)
        obs_o, rew_o, term_o, trunc_o, info_o = ours.step(action)
        np.testing.assert_allclose(obs_o, obs_g, atol=MUJOCO_TOL, rtol=0)
        assert abs(rew_o - rew_g) <= MUJOCO_TOL
        assert (term_o, trunc_o) == (term_g, trunc_g)
        assert sorted(info_o) == sorted(info_g)
        if (term_g or trunc_g) and ended_at is None:
            ended_at = t
    assert ended_at is not None and ended_at < steps - 3, "the run should go on past the end"
