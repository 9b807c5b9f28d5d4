"""One online CopAC run (docs/spec.md §10): 25 patient episodes on an injured brain, evaluated after each.

    python -m copac_cpp.experiments.run --task Pendulum-v1 --method copac --lesion 0.5 \
        --stim-dim 2 --episodes 25 --eval-episodes 10 --seed 0 --out runs/copac/pendulum

Methods: ``copac`` (CopAC with Q calibration), ``copac-no-qupdate``, ``copac-random`` (random
stimulation while collecting, argmax when evaluated), ``inverse`` (the inverse brain model),
``sac`` (SAC acting directly on the stimulation, learning from every patient step), ``mbpo``
(MBPO: SAC on the stimulation trained on rollouts of a learned model of M-bar) and
``copac-offline`` (``copac`` with the offline critic of ``train_offline_q``, CQL on healthy-brain
data, instead of the simulator-trained one).
Writes ``DIR/config.yaml``, ``DIR/progress.csv`` (one row per online episode) and
``DIR/summary.json``, and after every online episode a checkpoint in ``DIR/checkpoint/``
(run_checkpoint; removed when the run finishes): ``--resume`` continues a killed run from it to the
summary the uninterrupted run gives (all but ``wall_s``). Without ``--resume`` a directory that
already holds a run is refused, so no directory mixes two runs' files. Episode 0 is the
evaluation before any learning; every evaluation uses the same N episodes (seeds), for every
method. The healthy line is the unlesioned brain without stimulation, the injured line the
lesioned brain without stimulation, both on those episodes.
``--seed`` fixes the episodes' start states (training and evaluation); the injury
(``--injury-seed``), what is stimulated (``--stim-seed``) and the learner (``--learner-seed``:
f-hat, the search, the agent) each default to it and can vary alone.
The world critic and healthy brain are the packaged ones (``models/``; the README gives the
commands that regenerate them); ``--train-missing`` trains a missing world SAC agent first.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
import warnings
from pathlib import Path

import numpy as np
import yaml

import copac_cpp
from copac_cpp import _core, assets, brains, task_table
from copac_cpp.coprocessor import make_coprocessor_mdp, place_electrodes, recorder
from copac_cpp.electrodes import PLACEMENTS, silenced_electrodes
from copac_cpp.experiments import config as config_layer
from copac_cpp.experiments import train_world_sac
from copac_cpp.experiments.run_checkpoint import RunCheckpoint
from copac_cpp.experiments.run_dir import RunDir, progress_bar
from copac_cpp.tasks import MYOSUITE_TASK_IDS, PYTHON_TASK_IDS, make_task

METHODS = ("copac", "copac-no-qupdate", "copac-random", "inverse", "sac", "mbpo", "copac-offline")
# Options that change only the learner (or how the run is set up), not the patient and its
# evaluation episodes: the oracle bound of an injury ignores them. An option left out of here
# only costs the sweep extra oracle runs; one wrongly put here would share a bound between injuries.
LEARNER_ONLY_OPTIONS = (
    "method",
    "episodes",
    "learner_seed",
    "search",
    "fitter",
    "model_previous_action",
    "model_recorded",
    "collection_noise",
    "calibration_fit_period",
    "calibration_episodes",
    "calibration_first_episode",
    "train_missing",
    "out",
    "mbpo_rollouts_per_step",
    "mbpo_updates_per_step",
    "mbpo_sac_hidden",
    "mbpo_model_hidden",
    "mbpo_train_period",
    "resume",
    "threads",
)
# What a resumed run may change: how it is launched, not what it computes (--threads is bitwise)
RESUME_FREE_OPTIONS = ("resume", "out", "train_missing", "threads")
# The files a run writes in its directory (a directory holding any of them holds a run)
RUN_FILES = ("config.yaml", "progress.csv", "summary.json", "f_hat.mlp", "checkpoint")
# CopAC's variants as CopacSettings knows them: copac-offline is copac with the offline critic
COPAC_SETTINGS_METHOD = {"copac-offline": "copac"}
PROGRESS_FIELDS = [
    "episode",
    "train_return",
    "eval_mean",
    "eval_std",
    "env_steps",
    "wall_s",
    "envelope_events",
    "model_steps",
    "dropped_nonfinite",
    "model_fits_not_converged",
    "search_not_converged",
    "model_fit_s",
]


def eval_seed(seed: int) -> int:
    """The first evaluation episode's seed: the same for every method at a run seed."""
    return 1_000_000 + 1000 * seed


def build_parser() -> argparse.ArgumentParser:
    """The run's options (the oracle and the sweep take the same ones)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", required=True, help="task id, see copac_cpp.task_ids()")
    p.add_argument("--method", choices=METHODS, default="copac")
    p.add_argument("--lesion", type=float, default=0.5, help="lesioned fraction p in [0, 1]")
    p.add_argument("--stim-dim", type=int, default=2, help="stimulation channels d")
    p.add_argument("--episodes", type=int, default=25, help="online (patient) episodes")
    p.add_argument("--eval-episodes", type=int, default=10, help="evaluation episodes N after each")
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="the run's seed: the episodes' start states, and each of the three below left unset",
    )
    p.add_argument(
        "--injury-seed", type=int, default=None, help="which weights or units the lesion takes (default: --seed)"
    )
    p.add_argument(
        "--stim-seed",
        type=int,
        default=None,
        help="what is stimulated: an MLP brain's layer-2 units, a modular RNN's electrode placement "
        "(the icml and bryan presets are fixed) (default: --seed)",
    )
    p.add_argument(
        "--learner-seed",
        type=int,
        default=None,
        help="f-hat's initialisation, the search and the agent, SAC's networks (default: --seed)",
    )
    p.add_argument(
        "--search",
        choices=tuple(_core.stim_search_names()),  # the C++ search registry
        default="gradient",
        help="stimulation argmax (grid: the reference's, 100 per dimension; 50 for Q targets; "
        "lbfgs: Ceres' L-BFGS, the analysis path, allocates per decision)",
    )
    p.add_argument(
        "--fitter",
        choices=("adam", "lm"),
        default="adam",
        help="how CopAC fits f-hat: Adam minibatches (docs/spec.md §5) or Ceres' Levenberg-Marquardt "
        "with a held-out early stop",
    )
    p.add_argument(
        "--model-previous-action",
        action="store_true",
        help="CopAC's f-hat also reads the previous world action (docs/spec.md §11.8; for recurrent brains, "
        "whose action depends on their hidden state)",
    )
    p.add_argument(
        "--model-recorded",
        action="store_true",
        help="CopAC's f-hat also reads the electrodes' recording of M1 (docs/spec.md §11.8; a modular RNN "
        "brain); a recording model learnt beside it gives M-hat's f-hat a recording for Q calibration",
    )
    p.add_argument(
        "--collection-noise",
        type=float,
        default=0.0,
        help="CopAC: Gaussian noise on the argmax while collecting, its std this fraction of the amplitude "
        "(docs/spec.md §11.8; 0: the paper's collection)",
    )
    p.add_argument(
        "--calibration-fit-period",
        type=int,
        default=1000,
        help="M-hat steps between Q calibration fits (docs/spec.md §7 and the reference: 50, which over-trains)",
    )
    p.add_argument(
        "--calibration-episodes",
        type=int,
        default=5,
        help="M-hat episodes after each real episode (docs/spec.md §7: 5)",
    )
    p.add_argument(
        "--calibration-first-episode",
        type=int,
        default=4,
        help="the first real episode after which Q is calibrated (docs/spec.md §7 and the reference: 4)",
    )
    p.add_argument(
        "--brain",
        choices=tuple(_core.brain_names()),  # the C++ brain registry
        default=None,
        help="default: mlp for the Gym tasks, mrnn for the MyoSuite tasks",
    )
    p.add_argument(
        "--electrodes",
        choices=PLACEMENTS,
        default="icml",
        help="mRNN electrode placement (copac_cpp.electrodes): presets icml, bryan; chosen after the "
        "injury: perilesional (on surviving M1), probe (most responsive sites; its patient steps "
        "count as env_steps)",
    )
    p.add_argument(
        "--train-missing",
        action="store_true",
        help="train the task's world SAC agent (train_world_sac's budget, seed 0) if none is saved",
    )
    p.add_argument(
        "--perturb",
        nargs="*",
        default=[],
        metavar="NAME=SCALE",
        help="sim-to-real: gravity=SCALE and/or obs_scale=SCALE change the world of the online phase "
        "(M-bar and the reference lines); the world critic and M-hat keep the nominal one",
    )
    add_mbpo_arguments(p)
    p.add_argument(
        "--threads",
        type=int,
        choices=(1, 2),
        default=1,
        help="sac, mbpo: 2 runs SAC's twin critics (and the two actor samples) on two cores, with bitwise "
        "the same result",
    )
    p.add_argument("--out", required=True, help="run directory")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the run in --out from its last checkpoint (one after every online episode) with "
        "the same options; a finished run returns its summary, a directory without a checkpoint "
        "starts afresh",
    )
    config_layer.add_config_option(p)
    return p


def add_mbpo_arguments(p: argparse.ArgumentParser) -> None:
    """--mbpo-* sizes for short MBPO runs; the defaults are those of docs/spec.md §9."""
    g = p.add_argument_group("mbpo", "MBPO sizes (defaults: docs/spec.md §9)")
    g.add_argument("--mbpo-rollouts-per-step", type=int, default=400, help="model rollouts per real step")
    g.add_argument("--mbpo-updates-per-step", type=int, default=40, help="SAC updates per real step")
    g.add_argument("--mbpo-sac-hidden", type=int, nargs="+", default=[512, 512], help="SAC's hidden widths")
    g.add_argument(
        "--mbpo-model-hidden",
        type=int,
        nargs="+",
        default=[200, 200, 200, 200],
        help="each ensemble member's hidden widths (SiLU)",
    )
    g.add_argument("--mbpo-train-period", type=int, default=250, help="real steps between model fits")


def mbpo_settings(args, max_episode_steps: int):
    """docs/spec.md §9's MBPO with the run's --mbpo-* sizes. The real buffer holds the whole budget; the model
    buffer (SAC's replay, a FIFO) holds 5 epochs (episodes) of rollouts at the longest horizon the
    schedule reaches within the budget."""

    def make(buffer_size: int):
        return _core.MbpoSettings(
            rollouts_per_step=args.mbpo_rollouts_per_step,
            updates_per_step=args.mbpo_updates_per_step,
            sac_hidden=args.mbpo_sac_hidden,
            model_hidden=args.mbpo_model_hidden,
            model_train_period=args.mbpo_train_period,
            real_buffer_size=max(budget, args.mbpo_train_period),
            model_buffer_size=buffer_size,
            threads=args.threads,
            seed=seeds(args)["learner_seed"],
        )

    budget = args.episodes * max_episode_steps
    horizon = max(make(1).horizon_at(epoch) for epoch in range(1, args.episodes + 1))
    return make(max(1, 5 * max_episode_steps * args.mbpo_rollouts_per_step * horizon))


# The run's configuration: one field per option of build_parser (experiments/config.py)
RunConfig = config_layer.config_class(build_parser(), "RunConfig", __name__)


def parse_args(argv=None) -> RunConfig:
    """A RunConfig from the command line (``--config FILE.yaml`` first, the flags then override)."""
    return config_layer.parse(build_parser(), RunConfig, argv)


def seeds(args) -> dict:
    """The injury, stimulation and learner seeds: each --seed unless set."""

    def pick(value):
        return args.seed if value is None else value

    return dict(
        injury_seed=pick(args.injury_seed), stim_seed=pick(args.stim_seed), learner_seed=pick(args.learner_seed)
    )


def check_args(args, method_rules: bool = True) -> None:
    """Clear errors for what the C++ core would otherwise reject deep inside. method_rules=False
    checks only the injury and the episodes (for the oracle bound, which has no learner)."""
    if args.task not in copac_cpp.task_ids():
        raise ValueError(f"unknown task {args.task!r}; tasks: {', '.join(copac_cpp.task_ids())}")
    perturbation(args)  # a malformed --perturb fails before anything runs
    if not 0.0 <= args.lesion <= 1.0:
        raise ValueError(f"--lesion should be in [0, 1], got {args.lesion}")
    if args.episodes < 1 or args.eval_episodes < 1:
        raise ValueError("--episodes and --eval-episodes should be >= 1")
    if args.stim_dim < 1:
        raise ValueError(f"--stim-dim (stimulation channels) should be >= 1, got {args.stim_dim}")
    # every seed is derived from --seed (eval episodes at 1e6 + 1000 seed, training at 100003 seed + e)
    if not 0 <= args.seed < 2**40:
        raise ValueError(f"--seed should be in [0, 2^40), got {args.seed}")
    for name in ("injury_seed", "stim_seed", "learner_seed"):
        value = getattr(args, name, None)
        if value is not None and not 0 <= value < 2**63:
            raise ValueError(f"--{name.replace('_', '-')} should be in [0, 2^63), got {value}")
    if method_rules and args.search == "grid" and args.stim_dim > 3:
        raise ValueError(f"a grid over {args.stim_dim} channels is infeasible; use --search gradient, cem or lbfgs")
    if method_rules and getattr(args, "fitter", "adam") != "adam" and not args.method.startswith("copac"):
        raise ValueError(f"--fitter {args.fitter} fits CopAC's f-hat; --method {args.method} does not use it")
    for flag in ("model_previous_action", "model_recorded", "collection_noise"):
        if method_rules and getattr(args, flag, False) and not args.method.startswith("copac"):
            option = "--" + flag.replace("_", "-")
            raise ValueError(f"{option} is a CopAC option; --method {args.method} does not take it")
    if method_rules and getattr(args, "model_recorded", False) and default_brain(args) != "mrnn":
        raise ValueError("--model-recorded reads the electrodes' recording: it needs --brain mrnn")


def warn_if_stimulation_cannot_act(mdp) -> list[int]:
    """A lesion can silence every unit an electrode drives (docs/spec.md §3.2: the mask follows the
    stimulation); then that electrode's stimulation cannot change the brain. Warns listing exactly
    those electrodes (copac_cpp.electrodes.silenced_electrodes) and returns them."""
    state = mdp.brain_state()
    if state.get("kind") != "mrnn":
        return []
    weights = np.asarray(state["electrode_weights"])  # units x electrodes
    dead = silenced_electrodes(weights, state["unit_mask"])
    if dead:
        sites = ", ".join(f"{k}: unit {int(np.argmax(weights[:, k]))}" for k in dead)
        warnings.warn(
            f"electrodes {dead} drive only silenced M1 units: their stimulation cannot reach the brain "
            f"({len(dead)} of {weights.shape[1]}; strongest unit of each: {sites})",
            stacklevel=2,
        )
    return dead


def make_policy(args, q1, q2, envelope, task):
    """task: the Python task object for a Python task, else None."""
    root = str(assets.model_root())
    learner_seed = seeds(args)["learner_seed"]
    if args.method == "sac":
        # docs/spec.md §9: SB3's defaults; the replay buffer holds the whole budget when that is below 1e6
        spec = task if task is not None else make_task(args.task)
        settings = _core.SacSettings(
            buffer_size=min(1_000_000, args.episodes * spec.max_episode_steps), seed=learner_seed, threads=args.threads
        )
        return _core.SacStimulationPolicy(spec.obs_dim, args.stim_dim, envelope, settings)
    if args.method == "mbpo":
        spec = task if task is not None else make_task(args.task)
        return _core.MbpoStimulationPolicy(
            args.task, spec.obs_dim, args.stim_dim, envelope, mbpo_settings(args, spec.max_episode_steps)
        )
    if args.method == "inverse":
        actor = brains.world_actor(args.task)
        if task is not None:
            return _core.InverseModelPolicy.for_python_task(
                task.obs_dim, task.act_low, task.act_high, args.stim_dim, envelope.amplitude, actor, learner_seed
            )
        return _core.InverseModelPolicy(args.task, root, args.stim_dim, envelope.amplitude, actor, learner_seed)
    settings = _core.CopacSettings(COPAC_SETTINGS_METHOD.get(args.method, args.method), args.search)
    settings.fitter = args.fitter
    settings.model_previous_action = args.model_previous_action
    settings.model_recorded = args.model_recorded
    settings.collection_noise = args.collection_noise
    settings.calibration_fit_period = args.calibration_fit_period
    settings.calibration_episodes = args.calibration_episodes
    settings.calibration_first_episode = args.calibration_first_episode
    if task is not None:
        model_task = make_task(args.task) if settings.q_update else None  # M-hat's own instance, stepped from C++
        return python_task_agent(task, args.stim_dim, q1, q2, envelope, settings, learner_seed, model_task)
    return _core.CopacAgent(args.task, root, args.stim_dim, q1, q2, envelope, settings, learner_seed)


def python_task_agent(task, stim_dim: int, q1, q2, envelope, settings, seed: int, model_task=None):
    """A CopacAgent for a Gymnasium-backed task, its sizes (observations, action box) read from
    ``task``: the C++ agent cannot ask a Python task for them. ``model_task`` is M-hat's instance
    of the task (None without Q calibration)."""
    return _core.CopacAgent.for_python_task(
        task.obs_dim, task.act_low, task.act_high, stim_dim, q1, q2, envelope, settings, seed, model_task=model_task
    )


def python_episode(mdp, policy, seed: int, training: bool) -> dict:
    """run_episode for an M-bar whose task lives in Python: the same protocol, stepped here."""
    obs, total, steps = mdp.reset(seed), 0.0, 0
    act_dim = len(mdp.task.act_low)
    record = recorder(mdp)
    policy.perceive(None, record())
    while True:
        stim = policy.act(obs, training)
        next_obs, reward, terminated, truncated, info = mdp.step(stim)
        total += reward
        steps += 1
        if training:
            policy.observe(
                obs, info["applied_stimulation"], info["world_action"], reward, next_obs, terminated, truncated, act_dim
            )
        policy.perceive(info["world_action"], record(), terminated or truncated)
        if terminated or truncated:
            break
        obs = next_obs
    if training:
        policy.end_episode()
    return {"return": total, "steps": steps, "envelope_events": mdp.envelope_events, "unstable": False}


def python_evaluate(mdp, policy, episodes: int, first_seed: int):
    """evaluate for an M-bar whose task lives in Python."""
    returns = [python_episode(mdp, policy, first_seed + i, False)["return"] for i in range(episodes)]
    return float(np.mean(returns)), float(np.std(returns)), returns


def world_critics(args):
    """The task's world critic (the offline one for copac-offline); with --train-missing, trains the
    world SAC agent when none is saved."""
    if args.method == "copac-offline":
        return brains.offline_critics(args.task)
    try:
        return brains.world_critics(args.task)
    except FileNotFoundError:
        if not args.train_missing:
            raise
    config = train_world_sac.TrainWorldSacConfig(
        suite=task_table.info(args.task).suite,
        tasks=[args.task],
        seeds=[0],
        out=str(brains.TRAINED / "runs"),
        install=str(brains.TRAINED / "world"),
    )
    if args.task in MYOSUITE_TASK_IDS:  # 256-256 networks: two cores, and keep the best-evaluated agent
        config = dataclasses.replace(config, threads=2, eval_every=10000, keep_best=True)
    train_world_sac.train(config)
    return brains.world_critics(args.task)


PERTURBATIONS = {"gravity": "gravity_scale", "obs_scale": "obs_scale"}


def perturbation(args) -> dict:
    """--perturb NAME=SCALE ... as Task.set_perturbation's keyword arguments."""
    out = {}
    for item in getattr(args, "perturb", None) or []:
        name, _, value = item.partition("=")
        if name not in PERTURBATIONS or not value:
            raise ValueError(f"--perturb takes NAME=SCALE with NAME in {', '.join(PERTURBATIONS)}, got {item!r}")
        try:
            out[PERTURBATIONS[name]] = float(value)
        except ValueError:
            raise ValueError(f"--perturb {name}: {value!r} is not a number") from None
    return out


def default_brain(args) -> str:
    """--brain, else the task's kind: the modular RNN for the MyoSuite tasks, the MLP otherwise."""
    return args.brain or task_table.info(args.task).default_brain


def electrode_placement(args, brain: str, envelope):
    """The modular RNN's electrodes, placed once on the injured brain (a probe's steps are patient
    steps); None for the MLP brain."""
    if brain != "mrnn":
        return None
    s = seeds(args)
    return place_electrodes(
        args.task, args.electrodes, args.lesion, args.stim_dim, s["stim_seed"], envelope, injury_seed=s["injury_seed"]
    )


def coprocessor_mdp(args, brain: str, lesion: float, envelope, placement=None):
    """An M-bar of this run's injury (at `lesion`; 0 gives the healthy brain) in the run's world
    (perturbed with --perturb), with the electrodes of `placement` (else the --electrodes preset)."""
    s = seeds(args)
    mdp = make_coprocessor_mdp(
        args.task,
        brain,
        lesion,
        args.stim_dim,
        args.seed,
        placement if placement is not None else args.electrodes,
        envelope,
        injury_seed=s["injury_seed"],
        stim_seed=s["stim_seed"],
    )
    mdp.task.set_perturbation(**perturbation(args))
    return mdp


def evaluator(task_id: str):
    """evaluate(mdp, policy, episodes, first_seed) for the task: in C++, or stepped from Python."""
    return python_evaluate if task_id in PYTHON_TASK_IDS else _core.evaluate


def reference_lines(args, brain: str, envelope, evaluate, placement=None) -> tuple[float, float]:
    """The healthy and injured lines: no stimulation, unlesioned and lesioned brain, on the run's
    evaluation episodes."""
    n, first = args.eval_episodes, eval_seed(args.seed)
    lines = []
    for lesion in (0.0, args.lesion):
        mdp = coprocessor_mdp(args, brain, lesion, envelope, placement)
        lines.append(evaluate(mdp, _core.ZeroStimulation(mdp.task.obs_dim, args.stim_dim), n, first)[0])
    return lines[0], lines[1]


def run_files(out: Path) -> list[str]:
    """The run files already in directory `out`."""
    return [name for name in RUN_FILES if (out / name).exists()]


def option_differences(saved: dict, args, settings: dict | None) -> list[str]:
    """What differs between a run directory's config.yaml and this command (and the policy's
    settings, when given), each as 'option: saved -> now'."""
    out = []
    # as config.yaml records them: the brain and the seeds resolved
    effective = dict(vars(args), brain=default_brain(args), **seeds(args))
    for dest, now in effective.items():
        if dest in RESUME_FREE_OPTIONS or dest not in saved:
            continue
        if saved[dest] != now:
            out.append(f"--{dest.replace('_', '-')}: {saved[dest]!r} in the checkpoint's run, {now!r} now")
    if settings is not None:
        saved_settings = saved.get("settings") or {}
        for key in sorted(set(saved_settings) | set(settings)):
            if key not in RESUME_FREE_OPTIONS and saved_settings.get(key) != settings.get(key):
                out.append(
                    f"settings.{key}: {saved_settings.get(key)!r} in the checkpoint's run, "
                    f"{settings.get(key)!r} now"
                )
    return out


def check_resumable(out: Path, args, settings: dict | None) -> None:
    """ValueError naming every option that differs from the run saved in `out`."""
    try:
        saved = yaml_load(out / "config.yaml")
    except (OSError, ValueError) as e:
        raise ValueError(f"--resume: {out / 'config.yaml'} cannot be read ({e})") from None
    differences = option_differences(saved, args, settings)
    if differences:
        raise ValueError(
            f"--resume: {out} was run with other options; resume with the same ones or pick another "
            "--out:\n  " + "\n  ".join(differences)
        )


def yaml_load(path: Path) -> dict:
    values = yaml.safe_load(path.read_text())
    if not isinstance(values, dict):
        raise ValueError("not a mapping")
    return values


def prepare_run_dir(args) -> dict | None:
    """Before anything runs: the finished summary (--resume of a finished run), else None. Refuses a
    directory that holds a run unless --resume; with --resume and no checkpoint, clears the earlier
    attempt's files (nothing of it can be kept)."""
    out = Path(args.out)
    present = run_files(out)
    if not getattr(args, "resume", False):
        if present:
            raise ValueError(
                f"{out} already holds a run ({', '.join(present)}); pass --resume to continue or "
                "return it, or choose another --out"
            )
        return None
    if (out / "summary.json").is_file():
        check_resumable(out, args, None)
        return json.loads((out / "summary.json").read_text())
    if not RunCheckpoint(out / "checkpoint").exists():
        for name in present:
            path = out / name
            if path.is_dir():
                RunCheckpoint(path).remove()
            else:
                path.unlink()
    return None


def run(args, on_last_evaluation=None) -> dict:
    """The whole run; returns the summary (also written to DIR/summary.json).

    on_last_evaluation(policy, placement, brain, envelope), if given, is called after the last
    evaluation and before the policy's final fit, with the policy that evaluation measured (the
    replay video records its episodes there); its time is not counted in wall_s."""
    check_args(args)
    finished = prepare_run_dir(args)
    if finished is not None:
        return finished
    brain = default_brain(args)
    q1, q2 = world_critics(args)
    envelope = _core.EnvelopeSettings()
    placement = electrode_placement(args, brain, envelope)
    probe_steps = placement.probe_steps if placement else 0
    train_mdp, eval_mdp = (coprocessor_mdp(args, brain, args.lesion, envelope, placement) for _ in range(2))
    warn_if_stimulation_cannot_act(train_mdp)
    python_task = args.task in PYTHON_TASK_IDS
    run_episode = python_episode if python_task else _core.run_episode
    evaluate = evaluator(args.task)
    policy = make_policy(args, q1, q2, envelope, train_mdp.task if python_task else None)
    n, first = args.eval_episodes, eval_seed(args.seed)
    healthy, injured = reference_lines(args, brain, envelope, evaluate, placement)

    settings = policy.settings.as_dict() if args.method != "inverse" else {}
    config = dict(vars(args), brain=brain, **seeds(args), eval_first_seed=first, settings=settings)
    config.pop("resume", None)  # how the run was launched, not what it is
    checkpoint = RunCheckpoint(Path(args.out) / "checkpoint")
    state = None
    if getattr(args, "resume", False) and checkpoint.exists():
        check_resumable(Path(args.out), args, settings)
        state = checkpoint.load(policy, args.episodes)
    run_dir = RunDir(args.out, config, PROGRESS_FIELDS, resume=state is not None)
    if state is None:
        start = time.perf_counter()
        mean, std, _ = evaluate(eval_mdp, policy, n, first)
        eval_means, eval_stds, train_returns, env_steps, events = [mean], [std], [], probe_steps, 0
        run_dir.log(
            dict(
                episode=0,
                train_return="",
                eval_mean=mean,
                eval_std=std,
                env_steps=env_steps,
                wall_s=0.0,
                envelope_events=0,
                model_steps=0,
                dropped_nonfinite=0,
                model_fits_not_converged=0,
                search_not_converged=0,
                model_fit_s=0.0,
            )
        )
        done = 0
        fit_s_before = 0.0
    else:  # the rows past the checkpoint are repeated below
        done = state["episode"]
        run_dir.keep_rows_up_to("episode", done)
        start = time.perf_counter() - state["wall_s"]
        eval_means, eval_stds, train_returns = state["eval_means"], state["eval_stds"], state["train_returns"]
        env_steps, events = state["env_steps"], state["envelope_events"]
        # wall-clock time the agent's state does not carry, like wall_s
        fit_s_before = state.get("model_fit_s", 0.0)
    with progress_bar(args.episodes, f"{args.method} {args.task}", unit="episode", initial=done) as bar:
        for episode in range(done + 1, args.episodes + 1):
            result = run_episode(train_mdp, policy, 100_003 * args.seed + episode, True)
            mean, std, _ = evaluate(eval_mdp, policy, n, first)
            env_steps += result["steps"]
            events += result["envelope_events"]
            train_returns.append(result["return"])
            eval_means.append(mean)
            eval_stds.append(std)
            counters = getattr(policy, "counters", {})
            fit_s = fit_s_before + counters.get("model_fit_s", 0.0)
            run_dir.log(
                dict(
                    episode=episode,
                    train_return=result["return"],
                    eval_mean=mean,
                    eval_std=std,
                    env_steps=env_steps,
                    wall_s=round(time.perf_counter() - start, 3),
                    envelope_events=result["envelope_events"],
                    model_steps=counters.get("model_steps", 0),
                    dropped_nonfinite=counters.get("dropped_nonfinite", 0),
                    model_fits_not_converged=counters.get("model_fits_not_converged", 0),
                    search_not_converged=counters.get("search_not_converged", 0),
                    model_fit_s=round(fit_s, 3),
                )
            )
            checkpoint.save(
                policy,
                dict(
                    episode=episode,
                    eval_means=eval_means,
                    eval_stds=eval_stds,
                    train_returns=train_returns,
                    env_steps=env_steps,
                    envelope_events=events,
                    wall_s=time.perf_counter() - start,
                    model_fit_s=fit_s,
                ),
            )
            bar.set_postfix(eval=f"{mean:.1f}", train=f"{result['return']:.1f}")
            bar.update(1)
    hook_s = 0.0
    if on_last_evaluation is not None:
        hook_start = time.perf_counter()
        on_last_evaluation(policy, placement, brain, envelope)
        hook_s = time.perf_counter() - hook_start
    policy.finish()
    if hasattr(policy, "brain_model"):
        # the fitted f-hat, the file the deployable controller loads (cpp/controller)
        policy.brain_model.save(str(run_dir.path / "f_hat.mlp"))
    wall = time.perf_counter() - start - hook_s
    deficit = healthy - injured
    summary = dict(
        task=args.task,
        method=args.method,
        lesion=args.lesion,
        stim_dim=args.stim_dim,
        seed=args.seed,
        **seeds(args),
        search=args.search,
        fitter=args.fitter,
        model_previous_action=args.model_previous_action,
        model_recorded=args.model_recorded,
        collection_noise=args.collection_noise,
        calibration_first_episode=args.calibration_first_episode,
        brain=brain,
        electrodes=args.electrodes if brain == "mrnn" else None,
        eval_episodes=n,
        perturbation=perturbation(args),
        eval_returns=eval_means,
        eval_stds=eval_stds,
        train_returns=train_returns,
        healthy_return=healthy,
        injured_return=injured,
        recovered_fraction=[(r - injured) / deficit if deficit != 0 else None for r in eval_means],
        env_steps=env_steps,
        probe_steps=probe_steps,
        envelope_events=events,
        wall_s=wall,
    )
    run_dir.finish(summary)
    checkpoint.remove()  # after summary.json: a kill in between resumes to the summary
    return summary


def main(argv=None) -> None:
    args = parse_args(argv)
    try:
        s = run(args)
    except (ValueError, FileNotFoundError) as e:  # bad input: the message, not a traceback
        raise SystemExit(f"run: error: {e}") from None
    print(
        f"{s['method']} on {s['task']} (lesion {s['lesion']}, d = {s['stim_dim']}, seed {s['seed']}): "
        f"healthy {s['healthy_return']:.1f}, injured {s['injured_return']:.1f}"
    )
    for e in sorted({0, min(5, args.episodes), min(10, args.episodes), args.episodes}):
        print(f"  episode {e:2d}: evaluation {s['eval_returns'][e]:9.1f}  recovered {s['recovered_fraction'][e]:.2f}")
    probe = f" ({s['probe_steps']} of them probing electrode sites)" if s["probe_steps"] else ""
    print(f"  {s['env_steps']} patient steps{probe} in {s['wall_s']:.1f} s -> {args.out}")


if __name__ == "__main__":
    main()
