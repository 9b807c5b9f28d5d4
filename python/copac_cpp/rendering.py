"""Frames of a copac env: ``render_mode="rgb_array"`` and ``"human"``.

The C++ MuJoCo tasks (Reacher, Swimmer, InvertedDoublePendulum, the two MyoSuite tasks) are drawn
by MuJoCo's offscreen renderer on a headless EGL context in C++ (``_core.TaskRenderer``), from
the cameras Gymnasium's MuJoCo envs draw from (its per-env camera settings, its free camera
otherwise; the frames are Gymnasium's pixel for pixel), and for the MyoSuite tasks a free camera
on the moving part (MuJoCo's default free camera frames MyoSuite's whole room). Pendulum-v1
(analytic, no MuJoCo) and LunarLander-v2 (Box2D) are drawn by Gymnasium's own pygame renderers
from the task's state. ``"human"`` shows the same frames in a pygame window and needs a display.

No GL is touched until the first frame: an env made with a render mode steps exactly as one made
without, and a machine without EGL fails at the first ``render()`` with ``RenderUnavailable``.
"""

from __future__ import annotations

import os

import numpy as np

from . import _core

RENDER_MODES = ("human", "rgb_array")
FRAME_SIZE = 480  # Gymnasium's MujocoEnv default width and height

# Gymnasium 0.29.1's DEFAULT_CAMERA_CONFIG per *_v4.py env. Its renderer draws from the model's
# "track" camera when there is one (Swimmer), else from a free camera whose type stays FREE, so a
# config's trackbodyid has no effect and only distance and lookat matter.
_GYMNASIUM_CAMERAS = {
    "Reacher-v4": {},
    "Swimmer-v4": {"camera_name": "track"},
    "InvertedDoublePendulum-v4": {"distance": 4.1225, "lookat": (0.0, 0.0, 0.12250000000000005)},
}
# MuJoCo's default free camera frames MyoSuite's whole room, where the arm is a few pixels; a free
# camera on the moving part (the forearm; the hand's capitate) shows what the brain does.
_MYOSUITE_CAMERAS = {
    "myoElbowPose1D6MRandom-v0": {
        "lookat_body": "r_ulna_radius_hand",
        "distance": 1.2,
        "azimuth": 0.0,
        "elevation": -10.0,
    },  # from the side: the elbow's flexion
    "myoHandReachFixed-v0": {"lookat_body": "capitate", "distance": 0.45, "azimuth": 120.0, "elevation": -20.0},
}
CAMERAS = {**_GYMNASIUM_CAMERAS, **_MYOSUITE_CAMERAS}


def _quiet_pygame() -> None:
    """Gymnasium's 2-D renderers call pygame.init(), which complains on a headless machine while
    looking for a display and a sound card; offscreen frames need neither."""
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


def check_render_mode(render_mode) -> None:
    """ValueError unless ``render_mode`` is None or one of RENDER_MODES; RuntimeError for
    ``"human"`` without a display."""
    if render_mode is None:
        return
    if render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode should be None or one of {RENDER_MODES}, got {render_mode!r}")
    if render_mode == "human" and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise RuntimeError(
            "render_mode='human' needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set; "
            "use render_mode='rgb_array' (e.g. with gymnasium.wrappers.RecordVideo) on a headless machine"
        )


def render_fps(task) -> int:
    """Frames per second of real time: one frame a step."""
    return max(1, int(round(1.0 / task.dt)))


def camera_settings(task, task_id: str) -> "_core.CameraSettings":
    """The camera the reference env of ``task_id`` draws its rgb_array frames from."""
    if task_id not in CAMERAS:
        raise ValueError(f"no camera for task {task_id!r} (MuJoCo tasks: {', '.join(CAMERAS)})")
    config = CAMERAS[task_id]
    camera = _core.CameraSettings()
    if "camera_name" in config:
        camera.camera_id = _core.mujoco_camera_id(task, config["camera_name"])
    camera.model_free_camera = config.get("model_free_camera", False)
    if "distance" in config:
        camera.distance = config["distance"]
    if "lookat" in config:
        camera.lookat_geom_median = False
        camera.lookat = list(config["lookat"])
    if "lookat_body" in config:
        camera.lookat_body_id = _core.mujoco_body_id(task, config["lookat_body"])
        if camera.lookat_body_id < 0:
            raise ValueError(f"{task_id}'s model has no body {config['lookat_body']!r}")
    for name in ("azimuth", "elevation"):
        if name in config:
            setattr(camera, name, config[name])
    return camera


class MujocoFrames:
    """A C++ MuJoCo task's frames; the GL context is made at the first frame."""

    def __init__(self, task, task_id: str, width: int = FRAME_SIZE, height: int = FRAME_SIZE):
        self.task, self.task_id = task, task_id
        self.settings = _core.RenderSettings()
        self.settings.width, self.settings.height = int(width), int(height)
        self.settings.camera = camera_settings(task, task_id)
        self.settings.validate()
        self._renderer = None

    def __call__(self, last_action=None) -> np.ndarray:
        if self._renderer is None:
            self._renderer = _core.TaskRenderer(self.task, self.settings)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer = None


class PendulumFrames:
    """Pendulum-v1 through Gymnasium's own renderer, set to the C++ task's angle and last torque."""

    def __init__(self, task):
        from gymnasium.envs.classic_control.pendulum import PendulumEnv

        _quiet_pygame()
        self.task = task
        self._env = PendulumEnv(render_mode="rgb_array")

    def __call__(self, last_action=None) -> np.ndarray:
        qpos, qvel = self.task.get_state()
        self._env.state = np.array([qpos[0], qvel[0]])
        self._env.last_u = None if last_action is None else float(np.asarray(last_action).reshape(-1)[0])
        return self._env.render()

    def close(self) -> None:
        self._env.close()


class GymnasiumFrames:
    """A Gymnasium-backed task (LunarLander-v2) through its env's own renderer."""

    def __init__(self, task):
        _quiet_pygame()
        self.task = task

    def __call__(self, last_action=None) -> np.ndarray:
        return self.task.render_rgb()

    def close(self) -> None:
        self.task.close_render()


def frame_source(task, task_id: str, size: int | None = None):
    """The frame maker for ``task`` (a C++ task or a GymnasiumTask) of id ``task_id``: a callable
    ``(last_world_action) -> uint8 (H, W, 3)`` with ``close()``. ``size`` sets the MuJoCo
    tasks' square frame (default 480); the 2-D tasks draw at Gymnasium's own sizes."""
    if hasattr(task, "render_rgb"):
        return GymnasiumFrames(task)
    if task_id == "Pendulum-v1":
        return PendulumFrames(task)
    return MujocoFrames(task, task_id, size or FRAME_SIZE, size or FRAME_SIZE)


class HumanWindow:
    """A pygame window showing frames (render_mode="human")."""

    def __init__(self, title: str, fps: int):
        self.title, self.fps = title, fps
        self._screen = self._clock = None

    def show(self, frame: np.ndarray) -> None:
        import pygame

        if self._screen is None:
            pygame.init()
            pygame.display.init()
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption(self.title)
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        self._screen.blit(pygame.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1))), (0, 0))
        pygame.display.flip()
        self._clock.tick(self.fps)

    def close(self) -> None:
        if self._screen is not None:
            import pygame

            pygame.display.quit()
            self._screen = None


class RenderingStepped:
    """Wraps a stepped object (task, M-bar, M-hat) to remember the last world action, which
    Pendulum's frame draws, and to show a frame after each reset and step in human mode."""

    def __init__(self, stepped, after=None):
        self._stepped, self._after = stepped, after
        self.last_world_action = None

    def __getattr__(self, name):
        return getattr(self._stepped, name)

    def reset(self, seed):
        obs = self._stepped.reset(seed)
        self.last_world_action = None
        if self._after is not None:
            self._after()
        return obs

    def step(self, action):
        result = self._stepped.step(action)
        info = result[4]
        self.last_world_action = info.get("world_action", action) if isinstance(info, dict) else action
        if self._after is not None:
            self._after()
        return result
