"""Creating tasks by id: the C++ tasks, and LunarLander through Gymnasium's Box2D env."""

from __future__ import annotations

import gymnasium
import numpy as np

from . import _core, assets, task_table

PYTHON_TASK_IDS = task_table.ids(engine="gymnasium")
MYOSUITE_TASK_IDS = task_table.ids(suite="myo")


def task_ids() -> list[str]:
    """Every task id, in the order of docs/spec.md §2."""
    cpp = list(_core.cpp_task_ids())
    return cpp[:1] + list(PYTHON_TASK_IDS) + cpp[1:]


class GymnasiumTask:
    """A task backed by a Gymnasium env, with the same methods as the C++ ``Task``.

    Used for LunarLander-v2 (continuous), which stays on Gymnasium's own Box2D code. Box2D's
    world cannot be saved, so pickle and copy work outside an episode only (before the first
    reset or after an episode ended); mid-episode they raise TypeError.
    """

    def __init__(self, task_id: str, **kwargs):
        if task_id != "LunarLander-v2":
            raise ValueError(f"no Gymnasium-backed task {task_id!r}")
        self._kwargs = dict(kwargs)
        self._env = gymnasium.make("LunarLander-v2", continuous=True, **kwargs)
        self.id = task_id
        self.obs_dim = int(self._env.observation_space.shape[0])
        self.act_dim = int(self._env.action_space.shape[0])
        self.act_low = self._env.action_space.low.astype(np.float64)
        self.act_high = self._env.action_space.high.astype(np.float64)
        self.obs_low = self._env.observation_space.low.astype(np.float64)
        self.obs_high = self._env.observation_space.high.astype(np.float64)
        self.max_episode_steps = int(self._env.spec.max_episode_steps)
        self.dt = 1.0 / 50.0  # Gymnasium's LunarLander FPS
        self.obs_float32 = True
        self.elapsed_steps = 0
        self._active = False
        self._started = False
        self.perturbation = dict(gravity_scale=1.0, obs_scale=1.0)

    @property
    def episode_active(self) -> bool:
        return self._active

    def set_time_limit(self, max_episode_steps: int) -> None:
        """As the C++ Task's: the step that reaches the limit is truncated (Gymnasium's env rebuilt
        with that TimeLimit, so only outside an episode)."""
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps should be >= 1, got {max_episode_steps}")
        if self._started:
            raise RuntimeError(f"{self.id}: set the time limit before the first reset")
        self._env = gymnasium.make(
            "LunarLander-v2", continuous=True, max_episode_steps=int(max_episode_steps), **self._kwargs
        )
        self.max_episode_steps = int(max_episode_steps)
        self.set_perturbation(**self.perturbation)

    def continue_episode(self) -> None:
        """Re-opens an ended episode; Gymnasium's LunarLander steps on from its last state."""
        if not self._started:
            raise RuntimeError(f"{self.id}: no episode to continue; call reset first")
        self._active = True

    def __getstate__(self):
        if self._started:
            raise TypeError(
                f"{self.id}: a Box2D world cannot be pickled or copied once reset (its state cannot be "
                "saved); copy the env before its first reset"
            )
        return dict(
            task_id=self.id,
            kwargs=self._kwargs,
            perturbation=self.perturbation,
            max_episode_steps=self.max_episode_steps,
        )

    def __setstate__(self, state):
        self.__init__(state["task_id"], **state["kwargs"])
        if state["max_episode_steps"] != self.max_episode_steps:
            self.set_time_limit(state["max_episode_steps"])
        self.set_perturbation(**state["perturbation"])

    def set_perturbation(self, gravity_scale: float = 1.0, obs_scale: float = 1.0) -> None:
        """A sim-to-real perturbation from the next step on, like the C++ tasks': the Box2D world's
        gravity (Gymnasium's -10) and every observation scaled."""
        for name, value in (("gravity_scale", gravity_scale), ("obs_scale", obs_scale)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"Perturbation.{name} should be finite and > 0, got {value}")
        self._env.unwrapped.world.gravity = (0.0, self._env.unwrapped.gravity * gravity_scale)
        self.perturbation = dict(gravity_scale=float(gravity_scale), obs_scale=float(obs_scale))

    def render_rgb(self) -> np.ndarray:
        """The current frame from Gymnasium's own renderer (pygame, offscreen), uint8 (H, W, 3)."""
        env = self._env.unwrapped
        env.render_mode = "rgb_array"  # the env was made without one, so that steps never draw
        return env.render()

    def close_render(self) -> None:
        self._env.unwrapped.close()

    def reset(self, seed: int) -> np.ndarray:
        obs, _ = self._env.reset(seed=int(seed) % (2**32))
        self.elapsed_steps = 0
        self._active = True
        self._started = True
        return obs.astype(np.float64) * self.perturbation["obs_scale"]

    def step(self, action):
        if not self._active:
            raise RuntimeError(f"{self.id}: step called without an active episode; call reset first")
        action = np.asarray(action, dtype=np.float64)
        if action.ndim != 1:
            raise ValueError(f"action should be a 1-D array, got {action.ndim} dimensions")
        if action.size != self.act_dim:
            raise ValueError(f"action.size should be {self.act_dim}, got {action.size}")
        bad = np.flatnonzero(~np.isfinite(action))
        if bad.size:
            raise ValueError(f"action[{bad[0]}] is not finite ({action[bad[0]]})")
        obs, reward, terminated, truncated, info = self._env.step(action.astype(np.float32))
        self.elapsed_steps += 1
        if terminated or truncated:
            self._active = False
        obs = obs.astype(np.float64) * self.perturbation["obs_scale"]
        return obs, float(reward), bool(terminated), bool(truncated), dict(info)


def restore_task(task_id: str, state: bytes, perturbation: dict, max_episode_steps: int):
    """A C++ task rebuilt from the installed model files in the state ``Task.save_state`` gave: how
    tasks pickle and copy (``Task.__reduce__``)."""
    task = make_task(task_id)
    task.set_perturbation(**perturbation)
    task.set_time_limit(max_episode_steps)
    task.load_state(state)
    return task


def make_task(task_id: str):
    """Creates the task ``task_id`` (see ``task_ids()``): a C++ ``Task`` or a ``GymnasiumTask``."""
    if task_id in PYTHON_TASK_IDS:
        return GymnasiumTask(task_id)
    if task_id not in _core.cpp_task_ids():
        raise ValueError(f"unknown task id {task_id!r} (known: {', '.join(task_ids())})")
    root = assets.model_root()
    assets.install_gymnasium_models(root)
    if task_id in MYOSUITE_TASK_IDS and not assets.myosuite_installed(root):
        raise FileNotFoundError(
            f"MyoSuite model files not found under {root / 'myosuite'}; "
            "run `python -m copac_cpp.assets` to unpack them from the pinned myosuite wheel"
        )
    return _core.make_cpp_task(task_id, str(root))
