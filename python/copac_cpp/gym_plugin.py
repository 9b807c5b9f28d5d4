"""Gymnasium's plugin hook: ``copac/<task_id>`` exists in any interpreter that imports gymnasium.

The package declares ``register_envs`` under the entry-point group ``gymnasium.envs``
(pyproject.toml), which Gymnasium calls at the end of its own import, so that
``gymnasium.make("copac/Reacher-v4")`` works in a fresh process, a spawn or forkserver
worker among them, without importing copac_cpp first. This module imports nothing of copac:
Gymnasium loads it while it is itself half imported, and the env class is named by string,
so the extension loads only when an env is made.
"""

from __future__ import annotations

# task id -> (max_episode_steps, reward_threshold), the values Gymnasium 0.29.1 / MyoSuite 2.1
# register for their own ids (MyoSuite sets no reward threshold). tests/python/test_gymnasium_interop.py
# checks them against Gymnasium's registry and the C++ tasks.
ENVS: dict[str, tuple[int, float | None]] = {
    "Pendulum-v1": (200, None),
    "LunarLander-v2": (1000, 200.0),
    "Swimmer-v4": (1000, 360.0),
    "Reacher-v4": (50, -3.75),
    "InvertedDoublePendulum-v4": (1000, 9100.0),
    "myoElbowPose1D6MRandom-v0": (100, None),
    "myoHandReachFixed-v0": (100, None),
}

ENTRY_POINT = "copac_cpp.envs:TaskEnv"


def register_envs() -> None:
    """Registers ``copac/<id>`` for every task id (idempotent).

    The spec carries the task's time limit, so gymnasium.make adds TimeLimit as for Gymnasium's
    own ids; the env itself then never truncates on time (``own_time_limit=False``), so that
    ``gymnasium.make(id, max_episode_steps=n)`` gives episodes of n steps, shorter or longer.
    """
    # from the registration module: when Gymnasium calls this it has not bound gymnasium.register yet
    from gymnasium.envs.registration import register, registry

    for task_id, (max_episode_steps, reward_threshold) in ENVS.items():
        env_id = f"copac/{task_id}"
        if env_id not in registry:
            register(id=env_id, entry_point=ENTRY_POINT,
                     kwargs={"task_id": task_id, "own_time_limit": False},
                     max_episode_steps=max_episode_steps, reward_threshold=reward_threshold)
