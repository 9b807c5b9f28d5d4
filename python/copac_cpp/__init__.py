"""copac: Coprocessor Actor Critic (Pan et al., ICML 2024) on a C++ core.

``copac_cpp.make_task(id)`` creates a task; ``gymnasium.make("copac/<id>")`` wraps one as a
Gymnasium env; ``python -m copac_cpp.experiments.run`` runs CopAC's online phase. The numerics
live in the extension ``copac_cpp._core``.
"""

from . import _core, electrodes
from ._core import (
    Adam,
    BrainModel,
    CemSearch,
    CopacAgent,
    CopacSettings,
    CoprocessorMdp,
    Cql,
    CqlSettings,
    ElectrodeLayout,
    ElectrodeSettings,
    EnvelopeSettings,
    GradientSearch,
    GridSearch,
    InverseModelPolicy,
    LbfgsSearch,
    MbarSetup,
    MbpoSettings,
    MbpoStimulationPolicy,
    Mlp,
    ModelFileNotFound,
    ModelMdp,
    ModularRnn,
    MujocoError,
    Sac,
    SacSettings,
    SacStimulationPolicy,
    SacTrainer,
    StimSearch,
    StimulatedBrain,
    StimulationPolicy,
    Task,
    ZeroStimulation,
    brain_names,
    collect_rollouts,
    evaluate,
    run_episode,
)
from .coprocessor import CoprocessorEnv, coprocessor_env, model_env
from .envs import TaskEnv, register_envs
from .tasks import GymnasiumTask, make_task, task_ids

register_envs()

__all__ = [
    "Adam",
    "BrainModel",
    "CemSearch",
    "CopacAgent",
    "CopacSettings",
    "CoprocessorEnv",
    "CoprocessorMdp",
    "Cql",
    "CqlSettings",
    "ElectrodeLayout",
    "ElectrodeSettings",
    "EnvelopeSettings",
    "GradientSearch",
    "GridSearch",
    "GymnasiumTask",
    "InverseModelPolicy",
    "LbfgsSearch",
    "MbarSetup",
    "Mlp",
    "ModelFileNotFound",
    "ModelMdp",
    "ModularRnn",
    "MujocoError",
    "Sac",
    "SacSettings",
    "SacStimulationPolicy",
    "SacTrainer",
    "StimSearch",
    "StimulatedBrain",
    "StimulationPolicy",
    "Task",
    "TaskEnv",
    "ZeroStimulation",
    "brain_names",
    "collect_rollouts",
    "coprocessor_env",
    "evaluate",
    "make_task",
    "model_env",
    "register_envs",
    "run_episode",
    "task_ids",
    "_core",
    "electrodes",
]
__all__ += ["MbpoSettings", "MbpoStimulationPolicy"]
