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
from . import electrodes as electrode_placements
from .envs import SteppedEnv, task_observation_space
from .tasks import PYTHON_TASK_IDS, GymnasiumTask, make_task


class _PythonCoprocessorMdp:
    """M-bar for a Gymnasium-backed task: the same reset/step as the C++ CoprocessorMdp."""

    def __init__(self, task, stimulated_brain):
        self.task, self.stimulated_brain = task, stimulated_brain
        self.stim_dim = stimulated_brain.stim_dim
        self.envelope_events = 0
        self._obs = None

    def reset(self, seed):
        self._obs = self.task.reset(seed)
        self.stimulated_brain.reset(seed)
        self.envelope_events = 0
        return self._obs

    def step(self, stimulation):
        stimulation = np.asarray(stimulation, dtype=np.float64)
        if stimulation.shape != (self.stim_dim,):
            raise ValueError(f"stimulation.size should be {self.stim_dim}, got shape {stimulation.shape}")
        action, applied, changed = self.stimulated_brain.act(self._obs, stimulation)
        self.envelope_events += int(changed)
        obs, reward, terminated, truncated, info = self.task.step(action)
        self._obs = obs
        info.update(
            world_action=action,
            applied_stimulation=applied,
            envelope_changed=changed,
            envelope_events=self.envelope_events,
        )
        return obs, reward, terminated, truncated, info

    def brain_state(self):
        return self.stimulated_brain.brain_state()

    # the brain's state (see make_coprocessor_mdp); the task's state is the task's own
    @property
    def brain_state_size(self):
        return self.stimulated_brain.brain_state_size

    def get_brain_state(self):
        return self.stimulated_brain.get_brain_state()

    def set_brain_state(self, state):
        self.stimulated_brain.set_brain_state(state)

    def brain_act_from(self, state, obs, stimulation):
        return self.stimulated_brain.brain_act_from(state, obs, stimulation)

    def get_envelope_state(self):
        return self.stimulated_brain.get_envelope_state()

    def set_envelope_state(self, state):
        self.stimulated_brain.set_envelope_state(state)

    def recorded_activity(self):
        return self.stimulated_brain.recorded_activity()


def recorder(mdp):
    """A function of no arguments giving the electrodes' recording of M1 now
    (``mdp.recorded_activity()``), or None for a brain that records nothing (an MLP brain): what a
    Python episode loop hands ``policy.perceive``. Whether the brain records is asked once, not at
    every step."""
    try:
        mdp.recorded_activity()
    except ValueError:
        return lambda: None
    return mdp.recorded_activity


def probe_first_seed(seed: int) -> int:
    """The first episode seed of the probe placement's protocol at a run seed (apart from the
    runner's training and evaluation seeds)."""
    return 3_000_000 + 1000 * seed


def mbar_setup(
    task_id: str,
    brain: str = "mlp",
    lesion: float = 0.0,
    stim_dim: int = 2,
    injury_seed: int = 0,
    stim_seed: int = 0,
    electrode_layout: _core.ElectrodeLayout | None = None,
    envelope=None,
) -> _core.MbarSetup:
    """The C++ composition of an M-bar (cpp/copac/mbar_setup.h), with the package's model root and
    network directories; it validates every field (the lesion among them) when made."""
    return _core.MbarSetup(
        task_id=task_id,
        model_root=str(assets.model_root()),
        network_roots=brains.network_roots(),
        brain=brain,
        lesion=lesion,
        injury_seed=injury_seed,
        stim_dim=stim_dim,
        stim_seed=stim_seed,
        electrode_layout=electrode_layout,
        envelope=envelope or _core.EnvelopeSettings(),
    )


def injured_mrnn(task_id: str, lesion: float, seed: int) -> _core.ModularRnn:
    """The task's healthy modular RNN with a fraction ``lesion`` of its M1 units silenced (injury
    seed ``seed``), as the M-bar's brain has it (lesioned in C++, brain::InjuredModularRnn)."""
    return _core.injured_modular_rnn(mbar_setup(task_id, "mrnn", lesion, injury_seed=seed))


def place_electrodes(
    task_id: str,
    placement: str,
    lesion: float,
    stim_dim: int,
    seed: int,
    envelope=None,
    injury_seed: int | None = None,
    **options,
) -> electrode_placements.Placement:
    """Electrodes for the modular RNN brain of ``task_id`` injured with (lesion, injury_seed, which
    defaults to ``seed``); see ``copac_cpp.electrodes`` for the placements. K = stim_dim.
    ``perilesional`` and ``probe`` are chosen on the injured brain with placement seed ``seed``;
    ``probe`` steps the patient's M-bar (behind ``envelope``, pulses of its amplitude) from episode
    seed ``probe_first_seed(seed)`` on and reports those steps as ``probe_steps``. ``options`` go to
    perilesional_layout or probe_layout (e.g. candidates, repeats, sigma)."""
    electrode_placements.check_placement(placement)
    envelope = envelope or _core.EnvelopeSettings()
    if placement in ("icml", "bryan"):
        if options:
            raise ValueError(f"the {placement} preset takes no options, got {sorted(options)}")
        return electrode_placements.Placement(placement, electrode_placements.preset_layout(placement, stim_dim), seed)
    injury_seed = seed if injury_seed is None else injury_seed
    if placement == "perilesional":
        unit_mask = injured_mrnn(task_id, lesion, injury_seed).unit_mask
        layout = electrode_placements.perilesional_layout(unit_mask, stim_dim, seed, **options)
        return electrode_placements.Placement(placement, layout, seed)
    make_task(task_id)  # validates the id and installs the model files
    options.setdefault("first_episode_seed", probe_first_seed(seed))
    return electrode_placements.probe_layout(
        lambda layout: _core.make_coprocessor_mdp(
            mbar_setup(task_id, "mrnn", lesion, layout.count, injury_seed, seed, layout, envelope)
        ),
        stim_dim,
        seed,
        envelope.amplitude,
        **options,
    )


def make_coprocessor_mdp(
    task_id: str,
    brain: str = "mlp",
    lesion: float = 0.0,
    stim_dim: int = 2,
    seed: int = 0,
    electrodes="icml",
    envelope=None,
    *,
    injury_seed: int | None = None,
    stim_seed: int | None = None,
):
    """The M-bar object behind ``coprocessor_env`` (C++ for C++ tasks).

    It pickles and copies: ``mdp.recipe`` holds these arguments (with the electrode placement as
    chosen), from which a copy is built again before it loads the original's state.

    Two seeds, each ``seed`` unless given, so that they can vary alone: ``injury_seed`` picks what
    the lesion takes, ``stim_seed`` what is stimulated (an MLP brain's layer-2 units; a modular
    RNN's placement seed, which the fixed presets ignore).

    brain="mlp": the task's healthy SAC actor with a fraction ``lesion`` of its layer-2
    weights zeroed and ``stim_dim`` layer-2 units stimulated. brain="mrnn": the task's
    healthy modular RNN with a fraction ``lesion`` of its M1 units silenced, stimulated through
    ``electrodes``: a placement name (``icml``, ``bryan``,
    ``perilesional``, ``probe``; see ``copac_cpp.electrodes`` and ``place_electrodes``), a
    ``Placement`` or an ``ElectrodeLayout``. The M-bar's ``placement`` attribute holds the
    Placement; for ``probe``, ``placement.probe_steps`` patient steps were spent choosing the
    sites (on a separate M-bar of the same patient), which a runner should count.

    The M-bar exposes the brain's state: ``get_brain_state()``, ``set_brain_state(state)``,
    ``brain_act_from(state, obs, stimulation)`` (one step of f without advancing anything), and
    the envelope's own state separately (``get_envelope_state``, ``set_envelope_state``).
    """
    envelope = envelope or _core.EnvelopeSettings()
    mdp = _make_coprocessor_mdp(task_id, brain, lesion, stim_dim, seed, electrodes, envelope, injury_seed, stim_seed)
    # how to build it again (pickle and copy): the placement as chosen, not its name
    mdp.recipe = (
        "coprocessor",
        dict(
            task_id=task_id,
            brain=brain,
            lesion=lesion,
            stim_dim=stim_dim,
            seed=seed,
            electrodes=getattr(mdp, "placement", electrodes),
            envelope=envelope,
            injury_seed=injury_seed,
            stim_seed=stim_seed,
        ),
    )
    return mdp


def _make_coprocessor_mdp(task_id, brain, lesion, stim_dim, seed, electrodes, envelope, injury_seed, stim_seed):
    injury_seed = seed if injury_seed is None else injury_seed
    stim_seed = seed if stim_seed is None else stim_seed
    # electrode placements are chosen in Python (copac_cpp.electrodes) on the modular RNN's M1,
    # the one brain with electrodes; the composition itself, lesion included, is C++'s
    placement = None
    if brain == "mrnn":
        placement = _placement(task_id, electrodes, lesion, stim_dim, stim_seed, envelope, injury_seed)
    setup = mbar_setup(
        task_id, brain, lesion, stim_dim, injury_seed, stim_seed, placement and placement.layout, envelope
    )
    if task_id in PYTHON_TASK_IDS:
        task = make_task(task_id)
        return _PythonCoprocessorMdp(task, _core.make_stimulated_brain(setup, task))
    make_task(task_id)  # validates the id and installs the model files
    mdp = _core.make_coprocessor_mdp(setup)
    if placement is not None:
        mdp.placement = placement
    return mdp


def _placement(task_id, electrodes, lesion, stim_dim, stim_seed, envelope, injury_seed):
    """The modular RNN's electrodes as a Placement: a placement name, a Placement or a layout."""
    if isinstance(electrodes, str):
        return place_electrodes(task_id, electrodes, lesion, stim_dim, stim_seed, envelope, injury_seed=injury_seed)
    if isinstance(electrodes, electrode_placements.Placement):
        return electrodes
    if isinstance(electrodes, _core.ElectrodeLayout):
        return electrode_placements.Placement("layout", electrodes, stim_seed)
    raise ValueError(
        f"electrodes should be a placement name ({', '.join(electrode_placements.PLACEMENTS)}), "
        f"a Placement or an ElectrodeLayout, got {electrodes!r}"
    )


def _build_mdp(recipe: tuple):
    """The M-bar or M-hat a recipe of coprocessor_env / model_env describes, freshly built."""
    kind, arguments = recipe
    if kind == "coprocessor":
        return make_coprocessor_mdp(**arguments)
    if kind == "model":
        return _make_model_mdp(**arguments)
    raise ValueError(f"unknown coprocessor MDP recipe {kind!r}")


def _mdp_state(mdp, task_id: str):
    """What changes while ``mdp`` runs, as bytes (None for a Gymnasium-backed task outside an episode)."""
    if task_id in PYTHON_TASK_IDS:
        task = mdp.task  # the GymnasiumTask, or for M-hat the C++ face of it
        started = task._started if isinstance(task, GymnasiumTask) else task.episode_active or task.elapsed_steps > 0
        if started:
            raise TypeError(
                f"{task_id}: a Box2D world cannot be pickled or copied once reset (its state cannot "
                "be saved); copy the env before its first reset"
            )
        return None
    return mdp.save_state()


def _restore_mdp(recipe: tuple, state):
    mdp = _build_mdp(recipe)
    if state is not None:
        mdp.load_state(state)
    return mdp


def _reduce_mdp(mdp):
    """pickle / copy of an M-bar from make_coprocessor_mdp: its recipe and its state."""
    recipe = getattr(mdp, "recipe", None)
    if recipe is None:
        raise TypeError("this M-bar was built by hand; make it with make_coprocessor_mdp to pickle or copy it")
    return _restore_mdp, (recipe, _mdp_state(mdp, recipe[1]["task_id"]))


_core.CoprocessorMdp.__reduce__ = _reduce_mdp
_PythonCoprocessorMdp.__reduce__ = _reduce_mdp


class CoprocessorEnv(SteppedEnv):
    """An M-bar or M-hat as a Gymnasium env: actions are stimulations in the envelope's box.

    Made by coprocessor_env or model_env, it pickles and copies: the copy rebuilds the MDP from the
    same arguments (the same task, the same injured brain with its lesion and electrodes, the same
    envelope; a placement that was chosen, say by probing, is kept as it is rather than chosen again)
    and loads the state the original had (task, last observation, brain, envelope, envelope events),
    so both continue alike and independently.
    """

    def __init__(
        self, mdp, task_id: str, amplitude: float, recipe: tuple | None = None, render_mode: str | None = None
    ):
        self.mdp = mdp
        self.task_id = task_id
        self._recipe = recipe
        action_space = spaces.Box(-amplitude, amplitude, shape=(mdp.stim_dim,), dtype=np.float32)
        # frames are drawn from the world the MDP steps (its task), never from a copy
        super().__init__(
            mdp,
            task_observation_space(make_task(task_id)),
            action_space,
            render_mode=render_mode,
            task=mdp.task if render_mode else None,
            task_id=task_id,
        )

    def __getstate__(self):
        super().__getstate__()  # refuses an env that renders
        if self._recipe is None:
            raise TypeError(
                "this CoprocessorEnv wraps an MDP built by hand; make it with coprocessor_env or "
                "model_env to pickle or copy it"
            )
        state = {k: v for k, v in self.__dict__.items() if k not in ("mdp", "_stepped")}
        state["_mdp_state"] = _mdp_state(self.mdp, self.task_id)
        return state

    def __setstate__(self, state):
        state = dict(state)
        mdp_state = state.pop("_mdp_state")
        self.__dict__.update(state)
        mdp = _build_mdp(self._recipe)
        if mdp_state is not None:
            mdp.load_state(mdp_state)
        self.mdp = self._stepped = mdp

    def brain_state(self) -> dict:
        return self.mdp.brain_state()

    def get_brain_state(self) -> np.ndarray:
        """The brain's full state (see make_coprocessor_mdp); set it back with set_brain_state."""
        return self.mdp.get_brain_state()

    def set_brain_state(self, state) -> None:
        self.mdp.set_brain_state(state)

    def brain_act_from(self, state, obs, stimulation) -> np.ndarray:
        """The world action f(obs, stimulation) from brain ``state``, advancing nothing."""
        return self.mdp.brain_act_from(state, obs, stimulation)

    def recorded_activity(self) -> np.ndarray:
        """The electrode-weighted M1 rates (modular RNN brains)."""
        return self.mdp.recorded_activity()


def coprocessor_env(task_id: str, *args, render_mode: str | None = None, **kwargs) -> CoprocessorEnv:
    """M-bar as a ``gymnasium.Env`` over stimulations in [-5, 5]^stim_dim; every argument but
    ``render_mode`` is make_coprocessor_mdp's (brain, lesion, stim_dim, seed, electrodes, envelope,
    injury_seed, stim_seed), with its defaults. ``render_mode`` "rgb_array" or "human" draws the
    world (see copac_cpp.rendering)."""
    mdp = make_coprocessor_mdp(task_id, *args, **kwargs)
    envelope = mdp.recipe[1]["envelope"]
    return CoprocessorEnv(mdp, task_id, envelope.amplitude, mdp.recipe, render_mode=render_mode)


def model_env(task_id: str, brain_model: _core.Mlp, envelope=None, render_mode: str | None = None) -> CoprocessorEnv:
    """M-hat as a ``gymnasium.Env``: the task stepped with f-hat(obs, stimulation) rescaled to its box."""
    envelope = envelope or _core.EnvelopeSettings()
    mdp = _make_model_mdp(task_id, brain_model, envelope)
    recipe = ("model", dict(task_id=task_id, brain_model=brain_model, envelope=envelope))
    return CoprocessorEnv(mdp, task_id, envelope.amplitude, recipe, render_mode=render_mode)


def _make_model_mdp(task_id: str, brain_model: _core.Mlp, envelope):
    task = make_task(task_id)
    if task_id in PYTHON_TASK_IDS:  # the Gymnasium-backed task, stepped from C++
        return _core.ModelMdp.for_python_task(task, brain_model, envelope)
    return _core.ModelMdp(task_id, str(assets.model_root()), brain_model, envelope)
