"""The trained networks that ship with the package, and the brains built from them.

``models/world/<task>/`` holds each task's world SAC agent (``actor.mlp``: for the Gym tasks
the healthy MLP brain; ``critic0.mlp``, ``critic1.mlp``: the world critic Q), ``models/offline/<task>/``
the offline world critic learned by CQL from healthy-brain data (same files), and
``models/mrnn/<task>.rnn`` the healthy modular RNN brains of the MyoSuite tasks. The commands
that regenerate them are in the README. Networks trained on this machine for a task the
package lacks (``run --train-missing``) live under ``TRAINED`` in the same layout.
"""

from __future__ import annotations

import os
from pathlib import Path

from . import _core

MODELS = Path(__file__).resolve().parent / "models"
TRAINED = Path(os.environ.get("COPAC_TRAINED_MODELS", Path.home() / ".cache" / "copac" / "trained"))
WORLD_HOW = (
    "train it with python -m copac_cpp.experiments.train_world_sac --install models/world "
    "(then reinstall the package), or run with --train-missing"
)

OFFLINE_HOW = (
    "train it with python -m copac_cpp.experiments.train_offline_q --task {task} --episodes 1000 "
    "--out runs/offline/{task} --install models/offline (then reinstall the package)"
)


def network_roots() -> list[str]:
    """Where the brains' networks are looked for, in order (the C++ brain registry's BrainSpec.network_roots)."""
    return [str(MODELS), str(TRAINED)]


def _need(relative: str, how: str) -> Path:
    for root in (MODELS, TRAINED):
        if (root / relative).exists():
            return root / relative
    raise FileNotFoundError(f"{MODELS / relative} does not exist (nor under {TRAINED}); {how}")


def world_actor(task_id: str) -> _core.Mlp:
    """The world SAC actor of a task (obs -> 32 -> 32 -> [mean, log_std] for the Gym tasks)."""
    return _core.Mlp.load(str(_need(f"world/{task_id}/actor.mlp", WORLD_HOW)))


def world_critics(task_id: str) -> tuple[_core.Mlp, _core.Mlp]:
    """The twin world critic Q(s, a) of a task, actions in [-1, 1] units."""
    return tuple(_core.Mlp.load(str(_need(f"world/{task_id}/critic{i}.mlp", WORLD_HOW))) for i in range(2))


def offline_critics(task_id: str) -> tuple[_core.Mlp, _core.Mlp]:
    """The twin offline critic Q(s, a) of a task (CQL on healthy-brain rollouts), actions in [-1, 1] units."""
    how = OFFLINE_HOW.format(task=task_id)
    return tuple(_core.Mlp.load(str(_need(f"offline/{task_id}/critic{i}.mlp", how))) for i in range(2))


def healthy_mrnn(task_id: str) -> _core.ModularRnn:
    """The healthy modular RNN brain of a MyoSuite task."""
    return _core.ModularRnn.load(
        str(_need(f"mrnn/{task_id}.rnn", "train it with python -m copac_cpp.experiments.train_mrnn"))
    )
