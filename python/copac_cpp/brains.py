"""The trained networks that ship with the package, and the brains built from them.

``models/world/<task>/`` holds each task's world SAC agent (``actor.mlp``: for the Gym tasks
the healthy MLP brain; ``critic0.mlp``, ``critic1.mlp``: the world critic Q), and
``models/mrnn/<task>.rnn`` the healthy modular RNN brains of the MyoSuite tasks. The commands
that regenerate them are in the README.
"""

from __future__ import annotations

from pathlib import Path

from . import _core

MODELS = Path(__file__).resolve().parent / "models"


def _need(path: Path, how: str) -> Path:
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist; {how}, then reinstall the package")
    return path


def world_actor(task_id: str) -> _core.Mlp:
    """The world SAC actor of a task (obs -> 32 -> 32 -> [mean, log_std] for the Gym tasks)."""
    return _core.Mlp.load(str(_need(MODELS / "world" / task_id / "actor.mlp",
                                    "train it with python -m copac_cpp.experiments.train_world_sac --install models/world")))


def world_critics(task_id: str) -> tuple[_core.Mlp, _core.Mlp]:
    """The twin world critic Q(s, a) of a task, actions in [-1, 1] units."""
    how = "train it with python -m copac_cpp.experiments.train_world_sac --install models/world"
    return tuple(_core.Mlp.load(str(_need(MODELS / "world" / task_id / f"critic{i}.mlp", how))) for i in range(2))


def healthy_mrnn(task_id: str) -> _core.ModularRnn:
    """The healthy modular RNN brain of a MyoSuite task."""
    return _core.ModularRnn.load(str(_need(MODELS / "mrnn" / f"{task_id}.rnn",
                                           "train it with python -m copac_cpp.experiments.train_mrnn")))
