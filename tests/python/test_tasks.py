"""The Python face of the tasks: Gymnasium registration, env checker, bad input, determinism."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import copac_cpp

ALL_IDS = copac_cpp.task_ids()


def test_all_seven_tasks_are_known():
    assert ALL_IDS == [
        "Pendulum-v1",
        "LunarLander-v2",
        "Swimmer-v4",
        "Reacher-v4",
        "InvertedDoublePendulum-v4",
        "myoElbowPose1D6MRandom-v0",
        "myoHandReachFixed-v0",
    ]


@pytest.mark.parametrize("task_id", ALL_IDS)
def test_check_env_passes(task_id):
    env = gymnasium.make(f"copac/{task_id}")
    with warnings.catch_warnings():
        # infinite observation bounds and [-2, 2] torques are Gymnasium's own choices
        warnings.simplefilter("ignore", UserWarning)
        check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("task_id", ALL_IDS)
def test_dimensions_match_spec(task_id):
    expected = {
        "Pendulum-v1": (3, 1, 200),
        "LunarLander-v2": (8, 2, 1000),
        "Swimmer-v4": (8, 2, 1000),
        "Reacher-v4": (11, 2, 50),
        "InvertedDoublePendulum-v4": (11, 1, 1000),
        "myoElbowPose1D6MRandom-v0": (9, 6, 100),
        "myoHandReachFixed-v0": (115, 39, 100),
    }[task_id]
    task = copac_cpp.make_task(task_id)
    assert (task.obs_dim, task.act_dim, task.max_episode_steps) == expected
    obs = task.reset(3)
    assert obs.shape == (task.obs_dim,)


@pytest.mark.parametrize("task_id", ALL_IDS)
def test_same_seed_same_episode(task_id):
    def rollout(seed):
        env = gymnasium.make(f"copac/{task_id}")
        env.action_space.seed(seed)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(30):
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            trace.append(np.append(obs, reward))
            if terminated or truncated:
                break
        return np.concatenate(trace)

    a, b = rollout(11), rollout(11)
    np.testing.assert_array_equal(a, b)
    if task_id != "myoHandReachFixed-v0":  # the hand starts from one fixed state
        assert not np.array_equal(a, rollout(12))


@pytest.mark.parametrize("task_id", ALL_IDS)
def test_bad_actions_raise_and_the_task_survives(task_id):
    task = copac_cpp.make_task(task_id)
    task.reset(0)
    with pytest.raises(ValueError, match="size"):
        task.step(np.zeros(task.act_dim + 1))
    with pytest.raises(ValueError, match="not finite"):
        task.step(np.full(task.act_dim, np.nan))
    with pytest.raises(ValueError, match="not finite"):
        task.step(np.full(task.act_dim, np.inf))
    with pytest.raises(ValueError):
        task.step(np.zeros((1, task.act_dim)))
    obs, reward, *_ = task.step(np.zeros(task.act_dim))
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="Reset"):
        copac_cpp.make_task("Swimmer-v4").step(np.zeros(2))


def test_unknown_task_and_missing_models_raise():
    with pytest.raises(ValueError, match="unknown task id 'Hopper-v4'"):
        copac_cpp.make_task("Hopper-v4")
    with pytest.raises(FileNotFoundError, match="swimmer.xml"):
        copac_cpp._core.make_cpp_task("Swimmer-v4", "/nonexistent")
    with pytest.raises(copac_cpp.ModelFileNotFound):
        copac_cpp._core.make_cpp_task("myoElbowPose1D6MRandom-v0", "/nonexistent")


def test_missing_myosuite_models_name_the_fix(tmp_path, monkeypatch):
    monkeypatch.setenv("COPAC_MODEL_ROOT", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="copac_cpp.assets"):
        copac_cpp.make_task("myoHandReachFixed-v0")
    # Gymnasium's models are copied from the installed package on demand
    assert copac_cpp.make_task("Reacher-v4").obs_dim == 11


def test_state_round_trip():
    task = copac_cpp.make_task("InvertedDoublePendulum-v4")
    task.reset(5)
    for _ in range(3):
        task.step(np.array([0.3]))
    qpos, qvel = task.get_state()
    obs = task.set_state(qpos, qvel)
    np.testing.assert_array_equal(task.get_state()[0], qpos)
    with pytest.raises(ValueError, match="qpos.size should be 3"):
        task.set_state(qpos[:2], qvel)
    with pytest.raises(ValueError, match="not finite"):
        task.set_state(qpos * np.nan, qvel)
    assert obs.shape == (11,)


def test_inverted_double_pendulum_terminates_when_it_falls():
    task = copac_cpp.make_task("InvertedDoublePendulum-v4")
    task.reset(0)
    for step in range(1000):
        _, _, terminated, truncated, _ = task.step(np.array([1.0]))
        if terminated:
            break
    assert terminated and not truncated and step < 100


def test_the_task_table_and_the_registries_list_the_same_tasks():
    from copac_cpp import task_table

    assert [t.id for t in task_table.TASKS] == ALL_IDS
    cpp = set(copac_cpp._core.cpp_task_ids())
    assert {t.id for t in task_table.TASKS if t.engine == "cpp"} == cpp
    with pytest.raises(ValueError, match="unknown task 'Nope-v0'; tasks: Pendulum-v1"):
        task_table.info("Nope-v0")
