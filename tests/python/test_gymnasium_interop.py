"""copac from Gymnasium and from Stable-Baselines3's way of making envs (issue 14, parts 3-5).

- registration through Gymnasium's plugin entry point: a spawned interpreter that imports only
  gymnasium makes ``copac/<id>``;
- SB3's recipe without SB3: gymnasium.make with render_mode passed, then an AsyncVectorEnv with
  context="spawn", and a built env shipped to a worker (SubprocVecEnv([lambda: env]));
- pickle / cloudpickle / deepcopy of task envs, coprocessor envs, Mlp and the settings;
- Gymnasium's semantics: spec limits honoured both ways, reset options rejected, stepping on.

SB3 itself and torch are not test dependencies (bench/sb3_peer.py runs the real thing).
"""

from __future__ import annotations

import copy
import functools
import multiprocessing
import pickle
from pathlib import Path

import cloudpickle
import gymnasium
import numpy as np
import pytest

import copac_cpp
from copac_cpp import task_table

REPO = Path(__file__).resolve().parents[2]
COPIES = {
    "pickle": lambda x: pickle.loads(pickle.dumps(x)),
    "cloudpickle": lambda x: cloudpickle.loads(cloudpickle.dumps(x)),
    "deepcopy": copy.deepcopy,
    "copy": copy.copy,
}


@pytest.fixture
def plugin_on_path(tmp_path, monkeypatch):
    """A distribution on sys.path declaring pyproject.toml's gymnasium.envs entry point, as an
    installed copac_cpp does; spawned children inherit sys.path, so they see it too."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    entry_points = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["entry-points"]["gymnasium.envs"]
    info = tmp_path / "copac_cpp_plugin_under_test-0.0.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: copac_cpp_plugin_under_test\nVersion: 0.0.0\n")
    (info / "entry_points.txt").write_text(
        "[gymnasium.envs]\n" + "".join(f"{name} = {value}\n" for name, value in entry_points.items())
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    return entry_points


def _spawn(target, *args):
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    process = context.Process(target=target, args=(*args, queue))
    process.start()
    try:
        result = queue.get(timeout=60)
    finally:
        process.join(timeout=30)
    assert "error" not in result, result["error"]
    return result


# --- 3. registration through the plugin entry point ---


def test_registry_table_matches_gymnasium_and_the_tasks():
    for task_id, max_steps, threshold in ((t.id, t.max_episode_steps, t.reward_threshold) for t in task_table.TASKS):
        spec = gymnasium.spec(f"copac/{task_id}")
        assert (spec.max_episode_steps, spec.reward_threshold) == (max_steps, threshold)
        assert copac_cpp.make_task(task_id).max_episode_steps == max_steps
        if task_id not in copac_cpp.tasks.MYOSUITE_TASK_IDS:  # MyoSuite ids are not in Gymnasium
            peer = gymnasium.spec(task_id)
            assert (peer.max_episode_steps, peer.reward_threshold) == (max_steps, threshold), task_id
    assert gymnasium.spec("copac/Reacher-v4").reward_threshold == -3.75


def test_fresh_spawned_interpreter_makes_env_through_the_entry_point(plugin_on_path):
    import _spawn_worker

    assert plugin_on_path == {"copac": "copac_cpp.gym_plugin:register_envs"}
    child = _spawn(_spawn_worker.make_and_step, "copac/Reacher-v4", 7)
    assert child["imported_before"] is False
    assert (child["max_episode_steps"], child["reward_threshold"]) == (50, -3.75)
    env = gymnasium.make("copac/Reacher-v4")
    env.reset(seed=7)
    obs, reward, _, _, info = env.step(np.zeros(2, dtype=np.float32))
    np.testing.assert_array_equal(np.asarray(child["obs"], dtype=obs.dtype), obs)
    assert child["reward"] == reward and child["info"] == sorted(info) == ["reward_ctrl", "reward_dist"]


def test_without_the_entry_point_a_fresh_interpreter_does_not_know_the_ids():
    """The check above can fail: without the plugin on the path the spawned child raises."""
    import _spawn_worker

    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    process = context.Process(target=_spawn_worker.make_and_step, args=("copac/Reacher-v4", 0, queue))
    process.start()
    result = queue.get(timeout=60)
    process.join(timeout=30)
    if "error" not in result:
        pytest.skip("an installed copac_cpp with the entry point is on the path already")
    assert "NamespaceNotFound" in result["error"] or "copac" in result["error"]


# --- SB3's way of making envs, without SB3 ---


def _serial_trace(env_id, seeds, steps):
    envs = [gymnasium.make(env_id, render_mode=None) for _ in seeds]
    obs = [env.reset(seed=s)[0] for env, s in zip(envs, seeds)]
    trace = [np.stack(obs)]
    for _ in range(steps):
        rows = []
        for env in envs:
            o, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
            if terminated or truncated:  # AsyncVectorEnv's autoreset: the next obs starts a new episode
                o, _ = env.reset()
            rows.append(o)
        trace.append(np.stack(rows))
    return np.stack(trace)


def test_sb3_style_vector_env_with_spawn_workers(plugin_on_path):
    # make_vec_env calls gymnasium.make(id, render_mode=...); its default "rgb_array" would open a
    # renderer in each worker (test_render.py covers rendering), so this passes None
    env_fns = [functools.partial(gymnasium.make, "copac/Reacher-v4", render_mode=None) for _ in range(2)]
    vec = gymnasium.vector.AsyncVectorEnv(env_fns, context="spawn")
    try:
        obs, _ = vec.reset(seed=[3, 4])
        trace, truncations = [obs], 0
        for _ in range(55):  # past the 50-step limit: the workers truncate and reset themselves
            obs, _, terminated, truncated, infos = vec.step(np.zeros((2, 2), dtype=np.float32))
            trace.append(obs)
            truncations += int(truncated.sum())
            assert not terminated.any()
        assert "reward_dist" in infos
    finally:
        vec.close()
    assert truncations == 2
    np.testing.assert_array_equal(np.stack(trace), _serial_trace("copac/Reacher-v4", [3, 4], 55))


def _first_steps(env, steps=5):
    out = []
    for t in range(steps):
        obs, reward, terminated, truncated, info = env.step(
            np.full(env.action_space.shape, 0.3 * (-1) ** t, dtype=np.float32)
        )
        out.append((obs, reward, terminated, truncated, info))
    return out


def _ship_built_env(env):
    """SubprocVecEnv([lambda: env]) with a built env: the closure goes to a spawned worker."""
    vec = gymnasium.vector.AsyncVectorEnv([lambda: env], context="spawn")
    try:
        obs, _ = vec.reset(seed=[5])
        steps = [
            vec.step(np.full((1, *env.action_space.shape), 0.3 * (-1) ** t, dtype=np.float32))[0] for t in range(5)
        ]
    finally:
        vec.close()
    return obs[0], [s[0] for s in steps]


@pytest.mark.parametrize(
    "make",
    [
        lambda: gymnasium.make("copac/Pendulum-v1"),
        lambda: copac_cpp.coprocessor_env("Pendulum-v1", brain="mlp", lesion=0.5, stim_dim=2, seed=1),
    ],
    ids=["task env", "coprocessor env"],
)
def test_a_built_env_ships_to_a_spawned_worker(make):
    env = make()
    obs, steps = _ship_built_env(env)
    local = make()
    np.testing.assert_array_equal(obs, local.reset(seed=5)[0])
    for shipped, (expected, *_) in zip(steps, _first_steps(local)):
        np.testing.assert_array_equal(shipped, expected)


# --- 4. pickle and copy ---


def _assert_same_steps(a, b):
    for (oa, ra, ta, ua, ia), (ob, rb, tb, ub, ib) in zip(a, b):
        np.testing.assert_array_equal(oa, ob)
        assert (ra, ta, ua) == (rb, tb, ub)
        assert sorted(ia) == sorted(ib)
        for key in ia:
            np.testing.assert_array_equal(np.asarray(ia[key], dtype=object), np.asarray(ib[key], dtype=object))


# copy.copy of a wrapper is shallow, so not here (the task itself copies with copy.copy, below)
@pytest.mark.parametrize(
    "task_id,how",
    [
        ("Reacher-v4", "pickle"),
        ("Reacher-v4", "cloudpickle"),
        ("Reacher-v4", "deepcopy"),
        ("Pendulum-v1", "pickle"),
        ("myoElbowPose1D6MRandom-v0", "deepcopy"),
    ],
)
def test_task_env_copies_continue_alike_and_independently(task_id, how):
    env = gymnasium.make(f"copac/{task_id}")
    env.reset(seed=2)
    if task_id != "Pendulum-v1":
        env.unwrapped.task.set_perturbation(gravity_scale=1.3)
    _first_steps(env, 3)
    twin = COPIES[how](env)
    assert twin.unwrapped.task is not env.unwrapped.task
    assert twin.unwrapped.task.perturbation == env.unwrapped.task.perturbation
    ahead = _first_steps(twin, 6)  # the copy runs first: the original must not notice
    _assert_same_steps(_first_steps(env, 6), ahead)
    # the random stream of later resets is copied too
    np.testing.assert_array_equal(env.reset()[0], twin.reset()[0])


def test_a_copied_task_keeps_its_time_limit_and_episode_clock():
    task = copac_cpp.make_task("Reacher-v4")
    task.set_time_limit(7)
    task.reset(0)
    for _ in range(5):
        task.step(np.zeros(2))
    for twin in (pickle.loads(pickle.dumps(task)), copy.copy(task), copy.deepcopy(task)):
        assert twin is not task and type(twin) is type(task)
        assert (twin.elapsed_steps, twin.max_episode_steps) == (5, 7)
        assert twin.step(np.zeros(2))[3] is False and twin.step(np.zeros(2))[3] is True
    assert task.elapsed_steps == 5
    with pytest.raises(RuntimeError, match="not 'Reacher-v4'"):
        task.load_state(copac_cpp.make_task("Swimmer-v4").save_state())


def test_lunar_lander_copies_before_reset_and_refuses_mid_episode():
    env = gymnasium.make("copac/LunarLander-v2")
    twin = copy.deepcopy(env)
    np.testing.assert_array_equal(env.reset(seed=0)[0], twin.reset(seed=0)[0])
    with pytest.raises(TypeError, match="Box2D"):
        pickle.dumps(env)


@pytest.mark.parametrize(
    "kind,how",
    [
        ("mlp", "pickle"),
        ("mlp", "cloudpickle"),
        ("mlp", "deepcopy"),
        ("mrnn", "deepcopy"),
        ("model", "pickle"),
    ],
)
def test_coprocessor_env_copies_continue_alike(kind, how):
    envelope = copac_cpp.EnvelopeSettings(amplitude=5.0, max_slew=1.0, charge_budget=60.0)
    if kind == "mlp":
        env = copac_cpp.coprocessor_env("Reacher-v4", brain="mlp", lesion=0.5, stim_dim=2, seed=3, envelope=envelope)
    elif kind == "mrnn":
        env = copac_cpp.coprocessor_env(
            "myoElbowPose1D6MRandom-v0", brain="mrnn", lesion=0.5, stim_dim=2, seed=3, envelope=envelope
        )
    else:
        model = copac_cpp.Mlp([11 + 2, 16, 2], hidden="relu", output="tanh", seed=4)
        env = copac_cpp.model_env("Reacher-v4", model, envelope)
    env.reset(seed=9)
    _first_steps(env, 4)
    twin = COPIES[how](env)
    assert twin.mdp is not env.mdp
    if kind == "mrnn":
        np.testing.assert_array_equal(twin.get_brain_state(), env.get_brain_state())
        np.testing.assert_array_equal(twin.brain_state()["electrode_weights"], env.brain_state()["electrode_weights"])
        np.testing.assert_array_equal(twin.brain_state()["unit_mask"], env.brain_state()["unit_mask"])
    if kind != "model":
        np.testing.assert_array_equal(twin.mdp.get_envelope_state(), env.mdp.get_envelope_state())
    ahead = _first_steps(twin, 6)
    steps = _first_steps(env, 6)
    _assert_same_steps(steps, ahead)
    assert "world_action" in steps[0][4] and "reward_dist" in steps[0][4] or kind == "mrnn"


def test_coprocessor_env_state_is_checked_on_load():
    env = copac_cpp.coprocessor_env("Pendulum-v1", brain="mlp", lesion=0.5, stim_dim=2, seed=0)
    env.reset(seed=0)
    state = env.mdp.save_state()
    with pytest.raises(RuntimeError, match="truncated"):
        env.mdp.load_state(state[:-3])
    other = copac_cpp.coprocessor_env("Reacher-v4", brain="mlp", lesion=0.5, stim_dim=2, seed=0)
    with pytest.raises(RuntimeError, match="Pendulum-v1"):
        other.mdp.load_state(state)


@pytest.mark.parametrize("how", ["pickle", "deepcopy", "copy"])
def test_mlp_copies_are_exact_and_independent(how):
    mlp = copac_cpp.Mlp([5, 32, 32, 3], hidden="tanh", output="identity", seed=11)
    x = np.random.default_rng(0).standard_normal((8, 5)).astype(np.float32)
    twin = COPIES[how](mlp)
    np.testing.assert_array_equal(twin.parameters, mlp.parameters)
    np.testing.assert_array_equal(twin.forward(x), mlp.forward(x))
    assert twin.sizes == mlp.sizes
    twin.parameters = twin.parameters * 0.5
    assert not np.array_equal(twin.forward(x), mlp.forward(x))
    broken = copac_cpp.Mlp.__new__(copac_cpp.Mlp)
    with pytest.raises(RuntimeError, match="pickled Mlp"):
        broken.__setstate__(mlp.__getstate__()[:-5])


def test_modular_rnn_and_settings_copies():
    rnn = copac_cpp.brains.healthy_mrnn("myoElbowPose1D6MRandom-v0")
    rnn.silence_fraction("M1", 0.3, 1)
    twin = pickle.loads(pickle.dumps(rnn))
    np.testing.assert_array_equal(twin.unit_mask, rnn.unit_mask)
    np.testing.assert_array_equal(twin.recurrent, rnn.recurrent)

    envelope = copac_cpp.EnvelopeSettings(amplitude=3.0, max_slew=0.25, charge_budget=7.5)
    layout = copac_cpp.ElectrodeLayout.gaussian(100, [20.5, 61.0], 4.0, gain=1.5, decay=0.5)
    electrodes = copac_cpp.ElectrodeSettings(count=3, sigma=5.0, decay=0.7)
    for how in ("pickle", "deepcopy"):
        e = COPIES[how](envelope)
        assert (e.amplitude, e.max_slew, e.charge_budget) == (3.0, 0.25, 7.5)
        copied = COPIES[how](layout)
        np.testing.assert_array_equal(copied.weights, layout.weights)
        assert (copied.gain, copied.decay) == (1.5, 0.5)
        s = COPIES[how](electrodes)
        assert (s.count, s.sigma, s.decay) == (3, 5.0, 0.7)
    broken = copac_cpp.EnvelopeSettings.__new__(copac_cpp.EnvelopeSettings)
    with pytest.raises(ValueError, match="amplitude"):
        broken.__setstate__((-1.0, 0.0, 0.0))

    sac = copac_cpp.SacSettings(
        hidden=[64, 64], lr=1e-3, batch_size=100, seed=5, target_entropy=-0.5, threads=2, target_update_interval=3
    )
    twin = pickle.loads(pickle.dumps(sac))
    assert twin.as_dict() == sac.as_dict() and twin.lr == sac.lr and twin.threads == 2
    copac = copac_cpp.CopacSettings("copac-no-qupdate", "cem")
    copac.grid_points = 7
    copac.calibration_lr = 3.3e-4  # not a decimal in float32: the pickle keeps the float, not as_dict's rounding
    copac.fitter = "lm"
    copac.model_previous_action = copac.model_recorded = True
    copac.collection_noise = 0.3
    copac.calibration_first_episode = 2
    twin = pickle.loads(pickle.dumps(copac))
    assert twin.as_dict() == copac.as_dict() and twin.calibration_lr == copac.calibration_lr
    assert (twin.search, twin.fitter, twin.grid_points, twin.q_update) == ("cem", "lm", 7, False)
    assert twin.model_previous_action and twin.as_dict()["model"]["previous_action"] and twin.model_recorded
    assert twin.collection_noise == 0.3 and twin.calibration_first_episode == 2
    for settings in (sac, copac, copac_cpp.CqlSettings(), copac_cpp.MbpoSettings()):
        for how in ("copy", "deepcopy"):
            twin = COPIES[how](settings)
            assert twin is not settings and twin.as_dict() == settings.as_dict()


# --- 5. Gymnasium's semantics ---


@pytest.mark.parametrize("limit", [10, 80])
def test_max_episode_steps_is_honoured_both_ways(limit):
    env = gymnasium.make("copac/Reacher-v4", max_episode_steps=limit)  # the task's own limit is 50
    assert env.spec.max_episode_steps == limit
    env.reset(seed=0)
    ends = [env.step(np.zeros(2, dtype=np.float32))[3] for _ in range(limit)]
    assert ends == [False] * (limit - 1) + [True]


def test_a_bare_task_env_keeps_the_task_limit():
    env = copac_cpp.TaskEnv("Reacher-v4")
    env.reset(seed=0)
    ends = [env.step(np.zeros(2, dtype=np.float32))[3] for _ in range(50)]
    assert ends == [False] * 49 + [True]
    with pytest.raises(ValueError, match="max_episode_steps should be >= 1, got 0"):
        env.task.set_time_limit(0)


def test_reset_options_are_rejected_by_name():
    env = gymnasium.make("copac/Pendulum-v1")
    env.reset(seed=0, options=None)
    env.reset(seed=0, options={})
    with pytest.raises(ValueError, match=r"copac/Pendulum-v1: reset takes no options, got \['low'\]"):
        env.reset(seed=0, options={"low": -0.1})
    with pytest.raises(ValueError, match="reset takes no options"):
        copac_cpp.coprocessor_env("Pendulum-v1", stim_dim=2).reset(seed=0, options={"x": 1})


def test_stepping_before_any_reset_still_raises():
    env = copac_cpp.TaskEnv("Pendulum-v1")
    with pytest.raises(RuntimeError, match="call Reset first"):
        env.step(np.zeros(1, dtype=np.float32))


def test_step_info_of_the_myosuite_tasks_has_myosuite_keys():
    env = gymnasium.make("copac/myoElbowPose1D6MRandom-v0")
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.zeros(6, dtype=np.float32))
    assert {"rwd_dense", "rwd_sparse", "solved", "done", "time", "rwd_dict"} <= set(info)
    assert sorted(info["rwd_dict"]) == sorted(
        ["pose", "bonus", "penalty", "act_reg", "sparse", "solved", "done", "dense"]
    )
    assert info["rwd_dense"] == reward and info["done"] is terminated and isinstance(info["solved"], bool)
    assert info["rwd_sparse"] == info["rwd_dict"]["pose"] and info["time"] == pytest.approx(0.02)


def test_the_mbar_object_itself_copies():
    mdp = copac_cpp.coprocessor.make_coprocessor_mdp("Pendulum-v1", brain="mlp", lesion=0.5, stim_dim=2, seed=2)
    mdp.reset(4)
    mdp.step(np.array([1.0, -1.0]))
    twin = copy.deepcopy(mdp)
    for t in range(5):
        stim = np.array([0.5 * t, -2.0])
        a, b = mdp.step(stim), twin.step(stim)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[4]["world_action"], b[4]["world_action"])
    with pytest.raises(TypeError, match="built by hand"):
        pickle.dumps(copac_cpp._core.make_coprocessor_mdp(copac_cpp.coprocessor.mbar_setup("Pendulum-v1", "mlp", 0.5)))


def test_an_env_that_renders_refuses_to_pickle():
    try:
        env = gymnasium.make("copac/Pendulum-v1", render_mode="rgb_array")
    except Exception as error:  # no GL on this machine: test_render.py says so
        pytest.skip(f"no renderer: {error}")
    with pytest.raises(TypeError, match="renders does not pickle"):
        pickle.dumps(env)
    env.close()
