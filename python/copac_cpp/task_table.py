"""Every per-task fact the Python layer uses, in one table (docs/spec.md §2 and §3).

Everything else derives from it: which tasks Gymnasium steps, which are MyoSuite's, each task's
default brain, the world SAC networks and budgets of ``train_world_sac``, the injury table's task
lists. Adding a task to the project means one row here (plus its C++ file and registry line,
docs/design.md).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TaskInfo:
    id: str
    engine: str  # "cpp": stepped by the C++ core; "gymnasium": stepped by Gymnasium's own env
    suite: str  # "gym" or "myo": the world SAC suite of train_world_sac
    default_brain: str  # "mlp" (a lesioned SAC actor) or "mrnn" (the lesioned modular RNN)
    world_hidden: tuple[int, ...]  # the world SAC actor and critics' hidden sizes
    sac_budget: int  # world SAC env steps: where SAC had levelled off in this machine's runs
    published_sb3: str  # SB3 SAC (256-256) in the RL Baselines3 Zoo's benchmark.md, for orientation
    # what Gymnasium 0.29.1 / MyoSuite 2.1 register for the id (MyoSuite sets no reward threshold);
    # the copac/<id> envs carry them in their spec (gym_plugin)
    max_episode_steps: int
    reward_threshold: float | None


# The order is docs/spec.md §2's. The zoo table has no SAC row for the MuJoCo Swimmer, Reacher and
# InvertedDoublePendulum tasks, nor for MyoSuite; its rows used other network sizes and budgets.
TASKS: tuple[TaskInfo, ...] = (
    TaskInfo("Pendulum-v1", "cpp", "gym", "mlp", (32, 32), 20_000, "-157.0 ± 88.7 (Pendulum-v0, 20k steps)", 200, None),
    TaskInfo(
        "LunarLander-v2",
        "gymnasium",
        "gym",
        "mlp",
        (32, 32),
        300_000,
        "260.4 ± 65.5 (LunarLanderContinuous-v2, 500k steps)",
        1000,
        200.0,
    ),
    TaskInfo("Swimmer-v4", "cpp", "gym", "mlp", (32, 32), 300_000, "none published", 1000, 360.0),
    TaskInfo("Reacher-v4", "cpp", "gym", "mlp", (32, 32), 200_000, "none published", 50, -3.75),
    TaskInfo("InvertedDoublePendulum-v4", "cpp", "gym", "mlp", (32, 32), 200_000, "none published", 1000, 9100.0),
    TaskInfo("myoElbowPose1D6MRandom-v0", "cpp", "myo", "mrnn", (256, 256), 200_000, "none published", 100, None),
    # The reference trained 5M steps; here training returns levelled off near the task's ceiling by
    # 1.2M. Train it with --threads 2 --eval-every 10000 --keep-best.
    TaskInfo("myoHandReachFixed-v0", "cpp", "myo", "mrnn", (256, 256), 1_300_000, "none published", 100, None),
)
BY_ID = {t.id: t for t in TASKS}


def info(task_id: str) -> TaskInfo:
    """The row of ``task_id``; a ValueError listing the known ids otherwise."""
    try:
        return BY_ID[task_id]
    except KeyError:
        raise ValueError(f"unknown task {task_id!r}; tasks: {', '.join(BY_ID)}") from None


def ids(**where) -> tuple[str, ...]:
    """The ids of the rows whose fields equal ``where``, e.g. ``ids(suite="myo")``, in table order."""
    return tuple(t.id for t in TASKS if all(getattr(t, k) == v for k, v in where.items()))
