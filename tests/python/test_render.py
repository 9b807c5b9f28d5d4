"""render_mode: rgb_array frames of every task (MuJoCo headless through EGL in C++, Pendulum and
LunarLander through Gymnasium), RecordVideo, M-bar frames, and the errors."""

import gymnasium
import numpy as np
import pytest

import copac_cpp
from copac_cpp import _core, rendering

MUJOCO_IDS = [
    "Swimmer-v4",
    "Reacher-v4",
    "InvertedDoublePendulum-v4",
    "myoElbowPose1D6MRandom-v0",
    "myoHandReachFixed-v0",
]


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels whose colour moved by more than a rounding step."""
    return float(np.mean(np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 8))


def moved_state(task, fraction: float = 0.3):
    """A state apart from the current one: each joint pushed a fraction of its way, in radians or
    metres, so that every body of the scene moves (the MyoSuite joints within their ranges)."""
    qpos, qvel = task.get_state()
    return qpos + fraction * np.where(np.arange(qpos.size) % 2 == 0, 1.0, -1.0), np.zeros_like(qvel)


@pytest.mark.parametrize("task_id", MUJOCO_IDS)
def test_rgb_array_frames_of_every_mujoco_task(task_id):
    env = gymnasium.make(f"copac/{task_id}", render_mode="rgb_array")
    assert "rgb_array" in env.metadata["render_modes"] and env.metadata["render_fps"] > 0
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (480, 480, 3) and first.dtype == np.uint8
    assert first.std() > 5, "a frame of one colour shows no model"
    task = env.unwrapped.task
    qpos, qvel = moved_state(task)
    task.set_state(qpos, qvel)
    moved = env.render()
    assert changed_fraction(first, moved) > 0.002, f"{task_id}: moving the joints changed no pixel"
    env.close()


def test_frames_follow_the_steps_and_stepping_does_not_depend_on_rendering():
    plain = gymnasium.make("copac/Reacher-v4")
    drawn = gymnasium.make("copac/Reacher-v4", render_mode="rgb_array")
    obs_plain, _ = plain.reset(seed=3)
    obs_drawn, _ = drawn.reset(seed=3)
    before = drawn.render()
    assert np.array_equal(drawn.render(), before), "the same state draws the same frame"
    for _ in range(10):
        action = np.array([1.0, -1.0], dtype=np.float32)
        obs_plain, *_ = plain.step(action)
        obs_drawn, *_ = drawn.step(action)
        drawn.render()
    np.testing.assert_array_equal(obs_plain, obs_drawn)
    assert changed_fraction(before, drawn.render()) > 0.002


def test_swimmer_draws_from_its_track_camera():
    task = copac_cpp.make_task("Swimmer-v4")
    assert rendering.camera_settings(task, "Swimmer-v4").camera_id == _core.mujoco_camera_id(task, "track") >= 0
    assert rendering.camera_settings(task, "Reacher-v4").camera_id == -1


@pytest.mark.parametrize("task_id, shape", [("Pendulum-v1", (500, 500, 3)), ("LunarLander-v2", (400, 600, 3))])
def test_gymnasium_drawn_tasks(task_id, shape):
    env = gymnasium.make(f"copac/{task_id}", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    assert first.shape == shape and first.dtype == np.uint8
    for _ in range(15):
        env.step(env.action_space.high)
    assert changed_fraction(first, env.render()) > 0.001
    env.close()


def test_coprocessor_env_renders_its_world():
    env = copac_cpp.coprocessor_env("Reacher-v4", brain="mlp", lesion=0.5, stim_dim=2, seed=0, render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.shape == (480, 480, 3)
    for _ in range(10):
        env.step(np.full(2, 4.0, dtype=np.float32))
    assert changed_fraction(first, env.render()) > 0.002
    env.close()


def test_record_video_writes_a_file(tmp_path):
    env = gymnasium.make("copac/Reacher-v4", render_mode="rgb_array")  # 50 steps, never terminates
    env = gymnasium.wrappers.RecordVideo(env, str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(8):
        env.step(env.action_space.sample())
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_render_without_a_mode_warns_and_returns_none():
    env = gymnasium.make("copac/Reacher-v4")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.unwrapped.render() is None


def test_bad_render_modes_are_named(monkeypatch):
    with pytest.raises(ValueError, match="render_mode should be None or one of"):
        gymnasium.make("copac/Reacher-v4", render_mode="depth_array").unwrapped
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="needs a display"):
        copac_cpp.coprocessor_env("Pendulum-v1", render_mode="human")


def test_bad_frame_sizes_are_named():
    task = copac_cpp.make_task("Reacher-v4")
    settings = _core.RenderSettings()
    settings.width = 0
    with pytest.raises(ValueError, match=r"RenderSettings.width should be in \[1, 4096\], got 0"):
        _core.TaskRenderer(task, settings)
    settings.width, settings.camera.camera_id = 64, 99
    with pytest.raises(ValueError, match="camera_id"):
        _core.TaskRenderer(task, settings)
    with pytest.raises(ValueError, match="not a MuJoCo task"):
        _core.TaskRenderer(copac_cpp.make_task("Pendulum-v1"), _core.RenderSettings())


@pytest.mark.parametrize("task_id", ["Reacher-v4", "Swimmer-v4", "InvertedDoublePendulum-v4"])
def test_frames_match_gymnasiums_renderer(task_id, monkeypatch):
    """Gymnasium 0.29.1's own env on mujoco 2.3.3, drawn headless through EGL, and ours on MuJoCo
    2.2.2 draw the same state from the same camera: the same pixels up to rounding."""
    import mujoco

    monkeypatch.setenv("MUJOCO_GL", "egl")
    ref = gymnasium.make(task_id, render_mode="rgb_array")
    ref.reset(seed=0)
    ref.action_space.seed(0)
    for _ in range(5):
        ref.step(ref.action_space.sample())
    data = ref.unwrapped.data
    mujoco.mj_forward(ref.unwrapped.model, data)
    ours = gymnasium.make(f"copac/{task_id}", render_mode="rgb_array")
    ours.reset(seed=0)
    ours.unwrapped.task.set_state(data.qpos.copy(), data.qvel.copy())
    expected, got = ref.render(), ours.render()
    ref.close()
    assert got.shape == expected.shape
    assert changed_fraction(expected, got) < 0.001, f"{task_id}: the frames differ from Gymnasium's"


def test_human_mode_shows_a_frame_after_every_step(monkeypatch):
    """human: frames go to a pygame window after reset and each step (SDL's dummy video driver
    stands in for a display here)."""
    monkeypatch.setenv("DISPLAY", ":copac-test")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gymnasium.make("copac/Pendulum-v1", render_mode="human")
    shown = []
    window = env.unwrapped._window
    original = window.show
    monkeypatch.setattr(window, "show", lambda frame: (shown.append(frame.shape), original(frame)))
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.high)
    assert shown == [(500, 500, 3)] * 4
    assert env.unwrapped.render() is None
    env.close()
