"""copac: Coprocessor Actor Critic (Pan et al., ICML 2024) on a C++ core.

``copac_cpp.make_task(id)`` creates a task; ``gymnasium.make("copac/<id>")`` wraps one as a
Gymnasium env. The numerics live in the extension ``copac_cpp._core``.
"""

from . import _core
from ._core import (Adam, BrainModel, CoprocessorMdp, GridSearch, ElectrodeSettings, EnvelopeSettings, Mlp, ModelFileNotFound,
                    ModelMdp, ModularRnn, MujocoError, Sac, SacSettings, SacTrainer, StimulatedBrain, Task)
from .coprocessor import CoprocessorEnv, coprocessor_env, model_env
from .envs import TaskEnv, register_envs
from .tasks import GymnasiumTask, make_task, task_ids

register_envs()

__all__ = [
    "Adam", "BrainModel", "CoprocessorEnv", "GridSearch", "CoprocessorMdp", "ElectrodeSettings", "EnvelopeSettings", "GymnasiumTask",
    "Mlp", "ModelFileNotFound", "ModelMdp", "ModularRnn", "MujocoError", "Sac", "SacSettings",
    "SacTrainer", "StimulatedBrain", "Task", "TaskEnv", "coprocessor_env", "model_env",
    "make_task", "register_envs", "task_ids", "_core",
]
