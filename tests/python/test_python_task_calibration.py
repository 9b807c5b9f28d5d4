"""Q calibration on LunarLander: M-hat on the Gymnasium-backed task, stepped from C++ through
callbacks, with the calibration the C++ tasks use (tests/cpp/copac/q_calibration_test.cc)."""

import numpy as np
import pytest

import copac_cpp
from copac_cpp import brains
from copac_cpp.experiments.run import python_task_agent
from copac_cpp.tasks import GymnasiumTask

ENGINES_OFF = np.array([-0.8, 0.0])  # LunarLander fires its main engine above 0, a side engine beyond +-0.5


class RecordingTask(GymnasiumTask):
    """LunarLander as M-hat's task, keeping every transition C++ steps it through."""

    def __init__(self, **kwargs):
        super().__init__("LunarLander-v2", **kwargs)
        self.transitions = []  # (obs, action, reward, terminated, truncated, next_obs)
        self._obs = None

    def reset(self, seed):
        self._obs = super().reset(seed)
        return self._obs

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        self.transitions.append((self._obs, np.array(action, dtype=np.float64), reward, terminated, truncated, obs))
        self._obs = obs
        return obs, reward, terminated, truncated, info


def fast_settings(fit_period: int):
    """The C++ test's fit (more epochs at a higher rate) on the agent's schedule otherwise."""
    s = copac_cpp.CopacSettings("copac")
    s.calibration_fit_period = fit_period
    s.calibration_lr = 3e-3
    s.calibration_max_epochs = 200
    s.calibration_patience = 20
    s.calibration_min_improvement = 1e-6
    return s


def agent_on(model_task, settings):
    q1, q2 = brains.world_critics("LunarLander-v2")
    return python_task_agent(model_task, 2, q1, q2, copac_cpp.EnvelopeSettings(), settings, 0, model_task)


def teach_engines_off(agent, episodes: int) -> None:
    """Real episodes of a brain that never fires an engine, whatever the stimulation: f-hat learns
    that, so every M-hat episode is a free fall that crashes (terminated, reward -100)."""
    world, rng = GymnasiumTask("LunarLander-v2"), np.random.default_rng(0)
    obs = world.reset(0)
    for _ in range(episodes):
        for k in range(50):
            next_obs, reward, terminated, truncated, _ = world.step(rng.uniform(-1, 1, 2))
            agent.observe(obs, rng.uniform(-5, 5, 2), ENGINES_OFF, reward, next_obs, terminated, truncated, 2)
            obs = next_obs
            if terminated or truncated:
                obs = world.reset(k + 1)
        agent.end_episode()


def q_value(net, obs, action) -> float:
    return float(net.forward(np.concatenate([obs, action])[None].astype(np.float32))[0, 0])


def test_calibration_fits_terminal_transitions_to_their_reward():
    # the agent's own schedule after the fourth real episode: 500 warm-up steps, then 5 episodes
    # (about 850 steps), here with one fit, at M-hat step 600
    task = RecordingTask()
    fit_period = 300
    agent = agent_on(task, fast_settings(fit_period))
    teach_engines_off(agent, 4)
    counters = agent.counters
    assert counters["model_steps"] == len(task.transitions) > 500
    assert counters["calibration_fits"] >= 1
    assert np.allclose([t[1] for t in task.transitions], ENGINES_OFF, atol=0.1)  # M-hat acted through f-hat
    # the last fit saw every transition collected up to it
    terminal = [t for t in task.transitions[: counters["model_steps"] // fit_period * fit_period] if t[3]]
    assert len(terminal) >= 5
    critics, world = [agent.critic(0), agent.critic(1)], brains.world_critics("LunarLander-v2")
    f_hat = agent.brain_model

    def bootstrapped(t):  # r + gamma * min Q(s', f_hat(s', c')) with the world critics; f_hat ignores c here
        unit = f_hat.forward(np.concatenate([t[5], [0.0, 0.0]])[None].astype(np.float32))[0].astype(np.float64)
        return t[2] + 0.99 * min(q_value(q, t[5], unit) for q in world)

    for t in terminal:
        assert t[2] == -100.0  # a crash
        for q in critics:
            assert abs(q_value(q, t[0], t[1]) - t[2]) < 5.0
    # the test can fail: before calibration, and with a target that bootstraps, the values lie far from -100
    assert np.mean([abs(min(q_value(q, t[0], t[1]) for q in world) - t[2]) for t in terminal]) > 15.0
    assert np.mean([abs(bootstrapped(t) - t[2]) for t in terminal]) > 15.0


def test_the_python_task_reports_its_episode_ends_and_the_time_limit_unchanged():
    f_hat = copac_cpp.Mlp([10, 16, 2], output="tanh", seed=3)
    # a crash, through M-hat stepped from C++: the flags and reward are Gymnasium's
    task = RecordingTask()
    mhat = copac_cpp.ModelMdp.for_python_task(task, f_hat, copac_cpp.EnvelopeSettings())
    mhat.reset(5)
    for _ in range(1000):
        _, reward, terminated, truncated, _ = mhat.step(np.zeros(2))
        assert (reward, terminated, truncated) == task.transitions[-1][2:5]
        if terminated or truncated:
            break
    assert terminated and not truncated
    # a time limit truncates and is not an end of the MDP: Gymnasium's (the Python task reports it) and
    # the task's max_episode_steps below Gymnasium's (sim::Task adds it)
    reported, lowered = RecordingTask(max_episode_steps=20), RecordingTask()
    lowered.max_episode_steps = 20
    for task, python_truncates in ((reported, True), (lowered, False)):
        mhat = copac_cpp.ModelMdp.for_python_task(task, f_hat, copac_cpp.EnvelopeSettings())
        for seed in (1, 2):
            mhat.reset(seed)
            flags = [mhat.step(np.zeros(2))[2:4] for _ in range(20)]
            assert flags == [(False, False)] * 19 + [(False, True)]
            assert task.transitions[-1][3:5] == (False, python_truncates)
        with pytest.raises(RuntimeError, match="call Reset first"):
            mhat.step(np.zeros(2))


class FailingTask(GymnasiumTask):
    """LunarLander whose step raises after `after` steps."""

    def __init__(self, after: int):
        super().__init__("LunarLander-v2")
        self.after, self.steps = after, 0

    def step(self, action):
        self.steps += 1
        if self.steps > self.after:
            raise RuntimeError("the Box2D world fell apart")
        return super().step(action)


def test_an_exception_in_a_callback_surfaces_as_that_exception():
    agent = agent_on(FailingTask(after=30), fast_settings(1000))
    with pytest.raises(RuntimeError, match="the Box2D world fell apart") as caught:
        teach_engines_off(agent, 4)
    assert any("LunarLander-v2.step(action)" in note for note in caught.value.__notes__)

    class TupleReset(GymnasiumTask):  # Gymnasium's (obs, info), not the task's obs
        def reset(self, seed):
            return super().reset(seed), {}

    agent = agent_on(TupleReset("LunarLander-v2"), fast_settings(1000))
    with pytest.raises(ValueError, match="LunarLander-v2.reset should return an observation of 8 numbers"):
        teach_engines_off(agent, 4)

    class NanReward(GymnasiumTask):
        def step(self, action):
            obs, _, terminated, truncated, info = super().step(action)
            return obs, float("nan"), terminated, truncated, info

    agent = agent_on(NanReward("LunarLander-v2"), fast_settings(1000))
    with pytest.raises(ValueError, match="LunarLander-v2.step returned reward nan, not finite"):
        teach_engines_off(agent, 4)


def test_a_python_task_agent_rejects_what_does_not_fit():
    q1, q2 = brains.world_critics("LunarLander-v2")
    task, envelope = GymnasiumTask("LunarLander-v2"), copac_cpp.EnvelopeSettings()
    with pytest.raises(ValueError, match="pass model_task"):
        copac_cpp.CopacAgent.for_python_task(
            8, task.act_low, task.act_high, 2, q1, q2, envelope, copac_cpp.CopacSettings("copac"), 0
        )

    class NoTimeLimit:
        id, obs_dim, act_low, act_high = "bare", 8, task.act_low, task.act_high

    with pytest.raises(TypeError, match="needs the attribute 'max_episode_steps'"):
        copac_cpp.CopacAgent.for_python_task(
            8,
            task.act_low,
            task.act_high,
            2,
            q1,
            q2,
            envelope,
            copac_cpp.CopacSettings("copac"),
            0,
            model_task=NoTimeLimit(),
        )
    with pytest.raises(ValueError, match=r"model_task LunarLander-v2 \(obs_dim 8, .*\) is not the agent's task"):
        copac_cpp.CopacAgent.for_python_task(
            8,
            task.act_low,
            2 * task.act_high,
            2,
            q1,
            q2,
            envelope,
            copac_cpp.CopacSettings("copac"),
            0,
            model_task=task,
        )


def test_model_env_on_lunarlander_steps_the_box2d_world_through_f_hat():
    f_hat = copac_cpp.Mlp([10, 16, 2], output="tanh", seed=3)
    env = copac_cpp.model_env("LunarLander-v2", f_hat)
    obs, _ = env.reset(seed=1)
    again, _ = env.reset(seed=1)
    assert obs.shape == (8,) and obs.dtype == np.float32 and np.array_equal(obs, again)
    for _ in range(1000):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.all(np.abs(info["world_action"]) <= 1.0) and np.isfinite(reward)
        if terminated or truncated:
            break
    assert terminated or truncated
