"""Gymnasium's plugin hook: ``copac/<task_id>`` exists in any interpreter that imports gymnasium.

The package declares ``register_envs`` under the entry-point group ``gymnasium.envs``
(pyproject.toml), which Gymnasium calls at the end of its own import, so that
``gymnasium.make("copac/Reacher-v4")`` works in a fresh process, a spawn or forkserver
worker among them, without importing copac_cpp first. Gymnasium is then only half imported:
``gymnasium.register`` is not bound yet, so this uses Gymnasium's registration module, and the
env class is named by string.
"""

from __future__ import annotations

ENTRY_POINT = "copac_cpp.envs:TaskEnv"


def register_envs() -> None:
    """Registers ``copac/<id>`` for every task id (idempotent).

    The spec carries the limit and threshold Gymnasium (MyoSuite) registers for the id
    (copac_cpp.task_table), so gymnasium.make adds TimeLimit as for Gymnasium's own ids; the env
    itself then never truncates on time (``own_time_limit=False``), so that
    ``gymnasium.make(id, max_episode_steps=n)`` gives episodes of n steps, shorter or longer.
    """
    from gymnasium.envs.registration import register, registry

    from .task_table import TASKS

    for task in TASKS:
        env_id = f"copac/{task.id}"
        if env_id not in registry:
            register(
                id=env_id,
                entry_point=ENTRY_POINT,
                kwargs={"task_id": task.id, "own_time_limit": False},
                max_episode_steps=task.max_episode_steps,
                reward_threshold=task.reward_threshold,
            )
