"""One online CopAC run (SPEC 10): 25 patient episodes on an injured brain, evaluated after each.

    python -m copac_cpp.experiments.run --task Pendulum-v1 --method copac --lesion 0.5 \
        --stim-dim 2 --episodes 25 --eval-episodes 10 --seed 0 --out runs/copac/pendulum

Methods: ``copac`` (CopAC with Q calibration), ``copac-no-qupdate``, ``copac-random`` (random
stimulation while collecting, argmax when evaluated), ``inverse`` (the inverse brain model) and
``sac`` (SAC acting directly on the stimulation, learning from every patient step) and
``copac-offline`` (``copac`` with the offline critic of ``train_offline_q``, CQL on healthy-brain
data, instead of the simulator-trained one).
Writes ``DIR/config.yaml``, ``DIR/progress.csv`` (one row per online episode) and
``DIR/summary.json``. Episode 0 is the evaluation before any learning; every evaluation uses the
same N episodes (seeds), for every method. The healthy line is the unlesioned brain without
stimulation, the injured line the lesioned brain without stimulation, both on those episodes.
The world critic and healthy brain are the packaged ones (``models/``; the README gives the
commands that regenerate them); ``--train-missing`` trains a missing world SAC agent first.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import copac_cpp
from copac_cpp import _core, assets, brains
from copac_cpp.coprocessor import make_coprocessor_mdp
from copac_cpp.experiments import train_world_sac
from copac_cpp.experiments.run_dir import RunDir, progress_bar
from copac_cpp.tasks import MYOSUITE_TASK_IDS, PYTHON_TASK_IDS, make_task

METHODS = ("copac", "copac-no-qupdate", "copac-random", "inverse", "sac", "copac-offline")
# CopAC's variants as CopacSettings knows them: copac-offline is copac with the offline critic
COPAC_SETTINGS_METHOD = {"copac-offline": "copac"}
PROGRESS_FIELDS = ["episode", "train_return", "eval_mean", "eval_std", "env_steps", "wall_s",
                   "envelope_events", "model_steps"]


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
    p.add_argument("--seed", type=int, default=0, help="injury, stimulated-unit and learner seed")
    p.add_argument("--search", choices=("gradient", "grid", "cem"), default="gradient",
                   help="stimulation argmax (grid: the reference's, 100 per dimension; 50 for Q targets)")
    p.add_argument("--calibration-fit-period", type=int, default=1000,
                   help="M-hat steps between Q calibration fits (SPEC 7 and the reference: 50, which over-trains)")
    p.add_argument("--calibration-episodes", type=int, default=5,
                   help="M-hat episodes after each real episode (SPEC 7: 5)")
    p.add_argument("--brain", choices=("mlp", "mrnn"), default=None,
                   help="default: mlp for the Gym tasks, mrnn for the MyoSuite tasks")
    p.add_argument("--electrodes", choices=("icml", "bryan"), default="icml", help="mRNN electrode preset")
    p.add_argument("--train-missing", action="store_true",
                   help="train the task's world SAC agent (train_world_sac's budget, seed 0) if none is saved")
    p.add_argument("--perturb", nargs="*", default=[], metavar="NAME=SCALE",
                   help="sim-to-real: gravity=SCALE and/or obs_scale=SCALE change the world of the online phase "
                        "(M-bar and the reference lines); the world critic and M-hat keep the nominal one")
    p.add_argument("--out", required=True, help="run directory")
    return p


def parse_args(argv=None):
    return build_parser().parse_args(argv)


def check_args(args, method_rules: bool = True) -> None:
    """Clear errors for what the C++ core would otherwise reject deep inside. method_rules=False
    checks only the injury and the episodes (for the oracle bound, which has no learner)."""
    if args.task not in copac_cpp.task_ids():
        raise ValueError(f"unknown task {args.task!r}; tasks: {', '.join(copac_cpp.task_ids())}")
    if method_rules and args.task in PYTHON_TASK_IDS and args.method in ("copac", "copac-offline"):
        raise ValueError(f"Q calibration runs M-hat on a C++ task; {args.task} (Gymnasium's Box2D) supports "
                         f"--method copac-no-qupdate, copac-random, inverse and sac")
    perturbation(args)  # a malformed --perturb fails before anything runs
    if not 0.0 <= args.lesion <= 1.0:
        raise ValueError(f"--lesion should be in [0, 1], got {args.lesion}")
    if args.episodes < 1 or args.eval_episodes < 1:
        raise ValueError("--episodes and --eval-episodes should be >= 1")
    if args.stim_dim < 1:
        raise ValueError(f"--stim-dim should be >= 1, got {args.stim_dim}")
    if method_rules and args.search == "grid" and args.stim_dim > 3:
        raise ValueError(f"a grid over {args.stim_dim} channels is infeasible; use --search gradient or cem")


def warn_if_stimulation_cannot_act(mdp) -> None:
    """A lesion can silence every unit the electrodes drive (SPEC 3.2: the mask follows the
    stimulation); then no stimulation changes the brain and the run only measures the injury."""
    state = mdp.brain_state()
    if state.get("kind") != "mrnn":
        return
    weights = np.asarray(state["electrode_weights"]).T  # electrodes x units
    alive = np.asarray(state["unit_mask"])[: weights.shape[1]] > 0
    dead = [k for k in range(weights.shape[0]) if weights[k, alive].sum() < 1e-6 * weights[k].sum()]
    if dead:
        warnings.warn(f"electrodes {dead} drive only silenced M1 units: their stimulation cannot reach the brain",
                      stacklevel=2)


def make_policy(args, q1, q2, envelope, task):
    """task: the Python task object for a Python task, else None."""
    root = str(assets.model_root())
    if args.method == "sac":
        # SPEC 9: SB3's defaults; the replay buffer holds the whole budget when that is below 1e6
        spec = task if task is not None else make_task(args.task)
        settings = _core.SacSettings(buffer_size=min(1_000_000, args.episodes * spec.max_episode_steps),
                                     seed=args.seed)
        return _core.SacStimulationPolicy(spec.obs_dim, args.stim_dim, envelope, settings)
    if args.method == "inverse":
        actor = brains.world_actor(args.task)
        if task is not None:
            return _core.InverseModelPolicy.for_python_task(task.obs_dim, task.act_low, task.act_high, args.stim_dim,
                                                            envelope.amplitude, actor, args.seed)
        return _core.InverseModelPolicy(args.task, root, args.stim_dim, envelope.amplitude, actor, args.seed)
    settings = _core.CopacSettings(COPAC_SETTINGS_METHOD.get(args.method, args.method), args.search)
    settings.calibration_fit_period = args.calibration_fit_period
    settings.calibration_episodes = args.calibration_episodes
    if task is not None:
        return _core.CopacAgent.for_python_task(task.obs_dim, task.act_low, task.act_high, args.stim_dim, q1, q2,
                                                envelope, settings, args.seed)
    return _core.CopacAgent(args.task, root, args.stim_dim, q1, q2, envelope, settings, args.seed)


def python_episode(mdp, policy, seed: int, training: bool) -> dict:
    """run_episode for an M-bar whose task lives in Python: the same protocol, stepped here."""
    obs, total, steps = mdp.reset(seed), 0.0, 0
    act_dim = len(mdp.task.act_low)
    while True:
        stim = policy.act(obs, training)
        next_obs, reward, terminated, truncated, info = mdp.step(stim)
        total += reward
        steps += 1
        if training:
            policy.observe(obs, info["applied_stimulation"], info["world_action"], reward, next_obs, terminated,
                           truncated, act_dim)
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
    command = ["--tasks", args.task, "--seeds", "0", "--out", str(brains.TRAINED / "runs"),
               "--install", str(brains.TRAINED / "world")]
    if args.task in MYOSUITE_TASK_IDS:  # 256-256 networks: two cores, and keep the best-evaluated agent
        command += ["--suite", "myo", "--threads", "2", "--eval-every", "10000", "--keep-best"]
    else:
        command += ["--suite", "gym"]
    train_world_sac.main(command)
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
    return args.brain or ("mrnn" if args.task in MYOSUITE_TASK_IDS else "mlp")


def coprocessor_mdp(args, brain: str, lesion: float, envelope):
    """An M-bar of this run's injury (at `lesion`; 0 gives the healthy brain) in the run's world
    (perturbed with --perturb)."""
    mdp = make_coprocessor_mdp(args.task, brain, lesion, args.stim_dim, args.seed, args.electrodes, envelope)
    mdp.task.set_perturbation(**perturbation(args))
    return mdp


def evaluator(task_id: str):
    """evaluate(mdp, policy, episodes, first_seed) for the task: in C++, or stepped from Python."""
    return python_evaluate if task_id in PYTHON_TASK_IDS else _core.evaluate


def reference_lines(args, brain: str, envelope, evaluate) -> tuple[float, float]:
    """The healthy and injured lines: no stimulation, unlesioned and lesioned brain, on the run's
    evaluation episodes."""
    n, first = args.eval_episodes, eval_seed(args.seed)
    lines = []
    for lesion in (0.0, args.lesion):
        mdp = coprocessor_mdp(args, brain, lesion, envelope)
        lines.append(evaluate(mdp, _core.ZeroStimulation(mdp.task.obs_dim, args.stim_dim), n, first)[0])
    return lines[0], lines[1]


def run(args) -> dict:
    """The whole run; returns the summary (also written to DIR/summary.json)."""
    check_args(args)
    brain = default_brain(args)
    q1, q2 = world_critics(args)
    envelope = _core.EnvelopeSettings()
    train_mdp, eval_mdp = coprocessor_mdp(args, brain, args.lesion, envelope), coprocessor_mdp(
        args, brain, args.lesion, envelope)
    warn_if_stimulation_cannot_act(train_mdp)
    python_task = args.task in PYTHON_TASK_IDS
    run_episode = python_episode if python_task else _core.run_episode
    evaluate = evaluator(args.task)
    policy = make_policy(args, q1, q2, envelope, train_mdp.task if python_task else None)
    n, first = args.eval_episodes, eval_seed(args.seed)
    healthy, injured = reference_lines(args, brain, envelope, evaluate)

    config = dict(vars(args), brain=brain, eval_first_seed=first,
                  settings=policy.settings.as_dict() if args.method != "inverse" else {})
    run_dir = RunDir(args.out, config, PROGRESS_FIELDS)
    start = time.perf_counter()
    mean, std, _ = evaluate(eval_mdp, policy, n, first)
    eval_means, eval_stds, train_returns, env_steps, events = [mean], [std], [], 0, 0
    run_dir.log(dict(episode=0, train_return="", eval_mean=mean, eval_std=std, env_steps=0, wall_s=0.0,
                     envelope_events=0, model_steps=0))
    with progress_bar(args.episodes, f"{args.method} {args.task}", unit="episode") as bar:
        for episode in range(1, args.episodes + 1):
            result = run_episode(train_mdp, policy, 100_003 * args.seed + episode, True)
            mean, std, _ = evaluate(eval_mdp, policy, n, first)
            env_steps += result["steps"]
            events += result["envelope_events"]
            train_returns.append(result["return"])
            eval_means.append(mean)
            eval_stds.append(std)
            counters = getattr(policy, "counters", {})
            run_dir.log(dict(episode=episode, train_return=result["return"], eval_mean=mean, eval_std=std,
                             env_steps=env_steps, wall_s=round(time.perf_counter() - start, 3),
                             envelope_events=result["envelope_events"],
                             model_steps=counters.get("model_steps", 0)))
            bar.set_postfix(eval=f"{mean:.1f}", train=f"{result['return']:.1f}")
            bar.update(1)
    policy.finish()
    wall = time.perf_counter() - start
    deficit = healthy - injured
    summary = dict(task=args.task, method=args.method, lesion=args.lesion, stim_dim=args.stim_dim, seed=args.seed,
                   search=args.search, brain=brain, eval_episodes=n, perturbation=perturbation(args),
                   eval_returns=eval_means, eval_stds=eval_stds, train_returns=train_returns,
                   healthy_return=healthy, injured_return=injured,
                   recovered_fraction=[(r - injured) / deficit if deficit != 0 else None for r in eval_means],
                   env_steps=env_steps, envelope_events=events, wall_s=wall)
    run_dir.finish(summary)
    return summary


def main(argv=None) -> None:
    args = parse_args(argv)
    s = run(args)
    print(f"{s['method']} on {s['task']} (lesion {s['lesion']}, d = {s['stim_dim']}, seed {s['seed']}): "
          f"healthy {s['healthy_return']:.1f}, injured {s['injured_return']:.1f}")
    for e in sorted({0, min(5, args.episodes), min(10, args.episodes), args.episodes}):
        print(f"  episode {e:2d}: evaluation {s['eval_returns'][e]:9.1f}  recovered {s['recovered_fraction'][e]:.2f}")
    print(f"  {s['env_steps']} patient steps in {s['wall_s']:.1f} s -> {args.out}")


if __name__ == "__main__":
    main()
