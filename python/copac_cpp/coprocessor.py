"""The coprocessor MDP M-bar (task + injured brain, acting by stimulation) and the model MDP
M-hat (task + brain model f-hat) as Gymnasium environments.

    env = copac_cpp.coprocessor_env("Pendulum-v1", brain="mlp", lesion=0.5, stim_dim=2, seed=0)
    obs, _ = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    info["world_action"], info["envelope_events"]

Every stimulation passes the safety envelope before the brain sees it (in C++; the brain is
built behind it and cannot be reached otherwise).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from . import _core, assets, brains
from .envs import SteppedEnv, task_observation_space
from .tasks import MYOSUITE_TASK_IDS, PYTHON_TASK_IDS, make_task


class _PythonCoprocessorMdp:
    """M-bar for a Gymnasium-backed task: the same reset/step as the C++ CoprocessorMdp."""

    def __init__(self, task, stimulated_brain):
        self.task, self._brain = task, stimulated_brain
        self.stim_dim = stimulated_brain.stim_dim
        self.envelope_events = 0
        self._obs = None

    def reset(self, seed):
        self._obs = self.task.reset(seed)
        self._brain.reset(seed)
        self.envelope_events = 0
        return self._obs

    def step(self, stimulation):
        stimulation = np.asarray(stimulation, dtype=np.float64)
        if stimulation.shape != (self.stim_dim,):
            raise ValueError(f"stimulation.size should be {self.stim_dim}, got shape {stimulation.shape}")
        action, applied, changed = self._brain.act(self._obs, stimulation)
        self.envelope_events += int(changed)
        obs, reward, terminated, truncated, info = self.task.step(action)
        self._obs = obs
        info.update(world_action=action, applied_stimulation=applied, envelope_changed=changed,
                    envelope_events=self.envelope_events)
        return obs, reward, terminated, truncated, info

    def brain_state(self):
        return self._brain.brain_state()


def make_coprocessor_mdp(task_id: str, brain: str = "mlp", lesion: float = 0.0, stim_dim: int = 2,
                         seed: int = 0, electrodes: str = "icml", envelope=None):
    """The M-bar object behind ``coprocessor_env`` (C++ for C++ tasks).

    brain="mlp": the task's healthy SAC actor with a fraction ``lesion`` of its layer-2
    weights zeroed (injury seed = stimulated-unit seed = ``seed``). brain="mrnn": the task's
    healthy modular RNN with a fraction ``lesion`` of its M1 units silenced (injury seed
    ``seed``), stimulated through the ``electrodes`` preset ("icml" or "bryan").
    """
    envelope = envelope or _core.EnvelopeSettings()
    if not 0.0 <= lesion <= 1.0:
        raise ValueError(f"lesion should be in [0, 1], got {lesion}")
    if brain == "mlp":
        actor = brains.world_actor(task_id)
        if task_id in PYTHON_TASK_IDS:
            task = make_task(task_id)
            stimulated = _core.StimulatedBrain.with_mlp_brain(
                actor, task.act_low, task.act_high, lesion, seed, stim_dim, seed, envelope)
            return _PythonCoprocessorMdp(task, stimulated)
        make_task(task_id)  # validates the id and installs the model files
        return _core.CoprocessorMdp.with_mlp_brain(task_id, str(assets.model_root()), actor, lesion, seed,
                                                   stim_dim, seed, envelope)
    if brain == "mrnn":
        if task_id not in MYOSUITE_TASK_IDS:
            raise ValueError(f"the modular RNN brain is for the MyoSuite tasks, not {task_id}")
        rnn = brains.healthy_mrnn(task_id)
        rnn.silence_fraction("M1", lesion, seed)
        make_task(task_id)
        return _core.CoprocessorMdp.with_mrnn_brain(task_id, str(assets.model_root()), rnn,
                                                    _core.ElectrodeSettings.preset(electrodes, stim_dim), envelope)
    raise ValueError(f"brain should be 'mlp' or 'mrnn', got {brain!r}")


class CoprocessorEnv(SteppedEnv):
    """An M-bar or M-hat as a Gymnasium env: actions are stimulations in the envelope's box."""

    def __init__(self, mdp, task_id: str, amplitude: float):
        self.mdp = mdp
        action_space = spaces.Box(-amplitude, amplitude, shape=(mdp.stim_dim,), dtype=np.float32)
        super().__init__(mdp, task_observation_space(make_task(task_id)), action_space)

    def brain_state(self) -> dict:
        return self.mdp.brain_state()


def coprocessor_env(task_id: str, brain: str = "mlp", lesion: float = 0.0, stim_dim: int = 2, seed: int = 0,
                    electrodes: str = "icml", envelope=None) -> CoprocessorEnv:
    """M-bar as a ``gymnasium.Env`` over stimulations in [-5, 5]^stim_dim (see make_coprocessor_mdp)."""
    envelope = envelope or _core.EnvelopeSettings()
    mdp = make_coprocessor_mdp(task_id, brain, lesion, stim_dim, seed, electrodes, envelope)
    return CoprocessorEnv(mdp, task_id, envelope.amplitude)


def model_env(task_id: str, brain_model: _core.Mlp, envelope=None) -> CoprocessorEnv:
    """M-hat as a ``gymnasium.Env``: the task stepped with f-hat(obs, stimulation) rescaled to its box."""
    envelope = envelope or _core.EnvelopeSettings()
    task = make_task(task_id)
    if task_id in PYTHON_TASK_IDS:  # the Gymnasium-backed task, stepped from C++
        mdp = _core.ModelMdp.for_python_task(task, brain_model, envelope)
    else:
        mdp = _core.ModelMdp(task_id, str(assets.model_root()), brain_model, envelope)
    return CoprocessorEnv(mdp, task_id, envelope.amplitude)
