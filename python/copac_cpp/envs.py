"""Gymnasium environments over copac tasks, registered as ``copac/<task_id>``."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _core, gym_plugin, rendering
from .tasks import make_task


class SteppedEnv(gymnasium.Env):
    """A ``gymnasium.Env`` over any object with ``reset(seed) -> obs`` and
    ``step(action) -> (obs, reward, terminated, truncated, info)`` (a task, an M-bar, an M-hat).

    Each reset draws the C++ seed from ``self.np_random``: ``reset(seed=s)`` is reproducible and
    later unseeded resets continue the same random stream, as in Gymnasium's own envs. ``reset``
    takes no options (ValueError naming them otherwise). Stepping on after an episode ended
    continues from its last state, as Gymnasium's own envs do (their wrappers keep reporting
    ``truncated`` past the time limit; ``terminated`` is the task's rule on the new state).
    """

    metadata = {"render_modes": list(rendering.RENDER_MODES), "render_fps": 50}

    def __init__(
        self,
        stepped,
        observation_space: spaces.Box,
        action_space: spaces.Box,
        render_mode: str | None = None,
        task=None,
        task_id: str | None = None,
    ):
        """``render_mode`` (None, "rgb_array" or "human") draws ``task`` (of id ``task_id``), the
        world that ``stepped`` steps; see copac_cpp.rendering."""
        rendering.check_render_mode(render_mode)
        self.render_mode = render_mode
        self._frames = self._window = None
        if render_mode is not None:
            self.metadata = {**self.metadata, "render_fps": rendering.render_fps(task)}
            self._frames = rendering.frame_source(task, task_id)
            if render_mode == "human":
                self._window = rendering.HumanWindow(f"copac {task_id}", self.metadata["render_fps"])
            stepped = rendering.RenderingStepped(stepped, self.render if render_mode == "human" else None)
        self._stepped = stepped
        self.observation_space, self.action_space = observation_space, action_space
        self._obs_dtype = observation_space.dtype

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if options:
            raise ValueError(
                f"{self._name()}: reset takes no options, got {sorted(options)} (the start state "
                "comes from the seed; set a state with the task's set_state)"
            )
        super().reset(seed=seed)
        obs = self._stepped.reset(int(self.np_random.integers(0, 2**63 - 1)))
        return obs.astype(self._obs_dtype), {}

    def step(self, action):
        task = self._episode_task()
        if not task.episode_active and task.elapsed_steps > 0:
            task.continue_episode()  # after the end: go on from the last state, as Gymnasium's envs do
        obs, reward, terminated, truncated, info = self._stepped.step(np.asarray(action, dtype=np.float64))
        return obs.astype(self._obs_dtype), float(reward), bool(terminated), bool(truncated), info

    def __getstate__(self):
        if self.render_mode is not None:
            raise TypeError(
                f"{self._name()}: an env that renders does not pickle or copy (its renderer holds a "
                "GL context); copy one made without render_mode"
            )
        return self.__dict__.copy()

    def _episode_task(self):
        """The task whose episode the stepped object runs (itself, or an MDP's task)."""
        return getattr(self._stepped, "task", self._stepped)

    def render(self):
        """rgb_array: the current frame, uint8 (height, width, 3); human: shows it. Without a
        render mode: None, with Gymnasium's warning."""
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array' " "or 'human' when making the env"
            )
            return None
        frame = self._frames(self._stepped.last_world_action)
        if self._window is not None:
            self._window.show(frame)
            return None
        return frame

    def close(self):
        for part in (self._frames, self._window):
            if part is not None:
                part.close()
        super().close()

    def _name(self) -> str:
        return self.spec.id if self.spec is not None else type(self).__name__


def task_observation_space(task) -> spaces.Box:
    dtype = np.float32 if task.obs_float32 else np.float64
    return spaces.Box(np.asarray(task.obs_low, dtype=dtype), np.asarray(task.obs_high, dtype=dtype), dtype=dtype)


class TaskEnv(SteppedEnv):
    """One copac task (C++ or Gymnasium-backed) as a Gymnasium env.

    own_time_limit=True: the task truncates at its own limit (``task.max_episode_steps``), for a
    TaskEnv used bare. The registered ``copac/<id>`` envs pass False and leave the limit to the
    TimeLimit wrapper gymnasium.make adds from the spec, as Gymnasium's envs do, so that
    ``gymnasium.make(id, max_episode_steps=n)`` is honoured for any n.

    Pickle, copy and deepcopy give an independent env in the same state (the C++ task's full
    state; LunarLander only outside an episode, see GymnasiumTask).
    """

    def __init__(self, task_id: str, render_mode: str | None = None, own_time_limit: bool = True):
        self.task = make_task(task_id)
        action_space = spaces.Box(
            np.asarray(self.task.act_low, dtype=np.float32),
            np.asarray(self.task.act_high, dtype=np.float32),
            dtype=np.float32,
        )
        super().__init__(
            self.task,
            task_observation_space(self.task),
            action_space,
            render_mode=render_mode,
            task=self.task,
            task_id=task_id,
        )
        if not own_time_limit:
            self.task.set_time_limit(_core.Task.NO_TIME_LIMIT)


def register_envs() -> None:
    """Registers ``copac/<id>`` for every task id (idempotent); see gym_plugin.register_envs."""
    gym_plugin.register_envs()
