"""Train SAC on a task and evaluate it.

    python -m copac_cpp.experiments.train_sac --task Pendulum-v1 --steps 10000 \
        --hidden 64 64 --batch-size 100 --seed 0 --out runs/sac-pendulum

Writes ``DIR/config.yaml``, ``DIR/progress.csv`` (one row per training episode), the learner
``DIR/sac.ckpt`` (C++ tasks: the whole run, resumable with ``--resume``), the actor and twin
critic as standalone MLP files, and ``DIR/summary.json``. With ``--eval-every N``
``DIR/evaluations.csv`` holds the learning curve: the deterministic evaluation every N steps;
``--keep-best`` also keeps the networks of the best of those evaluations in ``DIR/best/``.
C++ tasks train inside C++ in chunks with the GIL released; Python tasks (LunarLander) step
the same learner from Python, and so does ``--obs-delay d``: SAC on the task seen d steps late
(copac_cpp.delayed_observations), whose actor reads the observation of d steps ago and the d
actions taken since, the teacher a modular RNN with that latency can imitate (train_mrnn);
``--action-rate-cost`` makes that teacher smooth enough to imitate:

    python -m copac_cpp.experiments.train_sac --task myoElbowPose1D6MRandom-v0 --steps 80000 \
        --obs-delay 2 --action-rate-cost 4 --eval-every 10000 --keep-best --out runs/elbow-late
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import time
from pathlib import Path

import numpy as np
import yaml

import copac_cpp
from copac_cpp import assets
from copac_cpp.delayed_observations import DelayedObservations
from copac_cpp.experiments import config as config_layer
from copac_cpp.experiments.run_dir import RunDir, progress_bar
from copac_cpp.tasks import PYTHON_TASK_IDS

PROGRESS_FIELDS = [
    "step",
    "episode",
    "episode_return",
    "episode_length",
    "critic_loss",
    "actor_loss",
    "alpha",
    "steps_per_s",
]
EVAL_SEED_OFFSET = 1_000_003
EVALUATION_FIELDS = ["step", "eval_return_mean", "eval_return_std", "eval_wall_s"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description="Train SAC (SB3 defaults) on a task.")
    p.add_argument("--task", required=True, help="task id, see copac_cpp.task_ids()")
    p.add_argument("--steps", type=int, required=True, help="environment steps")
    p.add_argument("--hidden", type=int, nargs="+", default=[256, 256])
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--buffer-size", type=int, default=1_000_000)
    p.add_argument("--learning-starts", type=int, default=100)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--tau", type=float, default=0.005)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--chunk", type=int, default=1000, help="env steps per C++ call (progress granularity)")
    p.add_argument("--out", required=True, help="run directory")
    p.add_argument("--resume", action="store_true", help="continue DIR/sac.ckpt to --steps in total")
    p.add_argument(
        "--checkpoint-every",
        type=float,
        default=600.0,
        metavar="SECONDS",
        help="wall seconds between checkpoints of a C++-task run (and one at the end)",
    )
    p.add_argument(
        "--eval-every",
        type=int,
        default=0,
        help="C++ tasks: also evaluate every N env steps into DIR/evaluations.csv (0: only at the end)",
    )
    p.add_argument(
        "--keep-best", action="store_true", help="with --eval-every: keep the best-evaluated networks in DIR/best/"
    )
    p.add_argument(
        "--obs-delay",
        type=int,
        default=0,
        help="train on the task seen this many steps late (Python-stepped; no --resume)",
    )
    p.add_argument(
        "--action-rate-cost",
        type=float,
        default=0.0,
        help="with --obs-delay: take this times mean((a_t - a_{t-1})^2) off the training reward (not the evaluation's)",
    )
    p.add_argument(
        "--threads",
        type=int,
        choices=[1, 2],
        default=1,
        help="2 runs the twin critics on two cores (same results; pays off at 256-256)",
    )
    config_layer.add_config_option(p)
    return p


TrainSacConfig = config_layer.config_class(build_parser(), "TrainSacConfig", __name__)


def check(args: TrainSacConfig) -> None:
    """What the options cannot say alone; a ValueError naming the option."""
    if args.task not in copac_cpp.task_ids():
        raise ValueError(f"unknown task {args.task!r}; known: {', '.join(copac_cpp.task_ids())}")
    if args.steps <= 0 or args.eval_episodes < 0 or args.chunk <= 0 or args.eval_every < 0:
        raise ValueError("--steps and --chunk should be positive, --eval-episodes and --eval-every >= 0")
    if args.eval_every and args.eval_episodes == 0:
        raise ValueError("--eval-every needs --eval-episodes > 0")
    if args.obs_delay < 0:
        raise ValueError(f"--obs-delay should be >= 0 steps, got {args.obs_delay}")
    if not args.action_rate_cost >= 0 or (args.action_rate_cost and not args.obs_delay):
        raise ValueError(f"--action-rate-cost should be >= 0 and needs --obs-delay, got {args.action_rate_cost}")
    if args.resume and stepped_from_python(args):
        raise ValueError("--resume is supported for C++ tasks without --obs-delay only")
    if args.keep_best and not args.eval_every:
        raise ValueError("--keep-best needs --eval-every")
    if not args.checkpoint_every > 0:
        raise ValueError(f"--checkpoint-every should be > 0 seconds, got {args.checkpoint_every}")


def stepped_from_python(args) -> bool:
    return args.task in PYTHON_TASK_IDS or args.obs_delay > 0


def parse_args(argv=None) -> TrainSacConfig:
    p = build_parser()
    args = config_layer.parse(p, TrainSacConfig, argv)
    try:
        check(args)
    except ValueError as e:
        p.error(str(e))
    return args


def make_settings(args) -> copac_cpp.SacSettings:
    return copac_cpp.SacSettings(
        hidden=args.hidden,
        lr=args.lr,
        buffer_size=min(args.buffer_size, args.steps),
        learning_starts=args.learning_starts,
        batch_size=args.batch_size,
        tau=args.tau,
        gamma=args.gamma,
        seed=args.seed,
        threads=args.threads,
    )


def save_networks(sac, directory) -> None:
    """The actor and twin critic as standalone MLP files."""
    directory.mkdir(parents=True, exist_ok=True)
    sac.actor_net().save(str(directory / "actor.mlp"))
    for i in range(2):
        sac.critic_net(i).save(str(directory / f"critic{i}.mlp"))


def replace_best(sac, best_dir, record: dict) -> None:
    """Writes the networks and best.json beside best_dir, then swaps the directories, so that a
    run stopped at any moment leaves one consistent best."""
    new, old = best_dir.with_name("best.new"), best_dir.with_name("best.old")
    shutil.rmtree(new, ignore_errors=True)
    save_networks(sac, new)
    (new / "best.json").write_text(json.dumps(record) + "\n")
    if best_dir.exists():
        best_dir.rename(old)
    new.rename(best_dir)
    shutil.rmtree(old, ignore_errors=True)


def read_best(best_dir) -> dict | None:
    """best.json of a --keep-best run ({step, eval_return_mean}), or None."""
    try:
        return json.loads((best_dir / "best.json").read_text())
    except FileNotFoundError:
        return None


def best_so_far(best_dir, env_steps: int) -> float:
    """The best evaluation a resumed run has kept. A best saved after its checkpoint does not
    count: the resumed run repeats those steps and finds it again."""
    best = read_best(best_dir)
    return best["eval_return_mean"] if best and best["step"] <= env_steps else -math.inf


class LearningCurve:
    """--eval-every: the deterministic evaluation every N env steps into evaluations.csv and, with
    --keep-best, the best-evaluated networks in DIR/best/."""

    def __init__(self, args, run: RunDir, evaluate, env_steps: int):
        self.args, self.evaluate = args, evaluate
        self.csv = run.csv("evaluations.csv", EVALUATION_FIELDS) if args.eval_every else None
        self.best_dir = run.path / "best"
        self.best = best_so_far(self.best_dir, env_steps) if args.resume else -math.inf
        self.seconds = 0.0  # spent evaluating, which a run's training wall time leaves out

    def after(self, sac, env_steps: int, n: int) -> None:
        """Called after n more env steps, env_steps in all."""
        every = self.args.eval_every
        if not self.csv or env_steps // every == (env_steps - n) // every:
            return
        start = time.perf_counter()
        returns = self.evaluate(self.args.eval_episodes)
        mean = float(np.mean(returns))
        self.csv.log(
            {
                "step": env_steps,
                "eval_return_mean": mean,
                "eval_return_std": float(np.std(returns)),
                "eval_wall_s": time.perf_counter() - start,
            }
        )
        self.seconds += time.perf_counter() - start
        if self.args.keep_best and mean > self.best:
            self.best = mean
            replace_best(sac, self.best_dir, {"step": env_steps, "eval_return_mean": mean})


def train_cpp_task(args, run: RunDir, settings):
    """Chunks of the C++ trainer; returns (sac, evaluate(episodes) -> returns, train wall s)."""
    root = str(assets.model_root())
    ckpt = run.path / "sac.ckpt"
    eval_task = copac_cpp.make_task(args.task)

    def evaluate(episodes):
        return trainer.evaluate(eval_task, episodes, args.seed + EVAL_SEED_OFFSET)

    if args.resume:
        # a budget raised on resume may let the buffer grow (its cap was min(buffer, steps))
        trainer = copac_cpp.SacTrainer.load(
            str(ckpt), args.task, root, threads=args.threads, buffer_size=settings.buffer_size
        )
        refuse_other_sizes(args, list(trainer.sac.settings.hidden), ckpt)
        run.keep_rows_up_to("step", trainer.env_steps)
    else:
        trainer = copac_cpp.SacTrainer(args.task, root, settings)
    curve = LearningCurve(args, run, evaluate, trainer.env_steps)
    episode, wall, saved = trainer.episodes, 0.0, time.perf_counter()
    with progress_bar(args.steps, args.task) as bar:
        bar.update(trainer.env_steps)
        while trainer.env_steps < args.steps:
            n = min(args.chunk, args.steps - trainer.env_steps)
            start = time.perf_counter()
            chunk = trainer.run(n)
            elapsed = time.perf_counter() - start
            wall += elapsed
            for ret, length, end in zip(chunk["episode_returns"], chunk["episode_lengths"], chunk["episode_end_steps"]):
                episode += 1
                run.log(
                    {
                        "step": end,
                        "episode": episode,
                        "episode_return": ret,
                        "episode_length": length,
                        "critic_loss": chunk["critic_loss"],
                        "actor_loss": chunk["actor_loss"],
                        "alpha": chunk["alpha"],
                        "steps_per_s": n / elapsed,
                    }
                )
            bar.update(n)
            bar.set_postfix(ret=f"{chunk['episode_returns'][-1]:.1f}" if chunk["episode_returns"] else "-")
            curve.after(trainer.sac, trainer.env_steps, n)
            if time.perf_counter() - saved > args.checkpoint_every:  # a long run survives being stopped
                trainer.save(str(ckpt), with_buffer=True)
                saved = time.perf_counter()
    trainer.save(str(ckpt), with_buffer=True)
    return trainer.sac, evaluate, wall


def train_python_task(args, run: RunDir, settings):
    """The same learner stepped from Python: Gymnasium-backed tasks, and any task seen late."""

    def make(rate_cost):
        task = copac_cpp.make_task(args.task)
        return DelayedObservations(task, args.obs_delay, rate_cost) if args.obs_delay else task

    task, eval_task = make(args.action_rate_cost), make(0.0)
    sac = copac_cpp.Sac(task.obs_dim, task.act_dim, settings)
    low, high = task.act_low, task.act_high

    def to_task(unit):
        return low + 0.5 * (unit + 1.0) * (high - low)

    def evaluate(episodes):
        """The same episodes at every call."""
        eval_rng, returns = np.random.default_rng(args.seed + EVAL_SEED_OFFSET), []
        for _ in range(episodes):
            o, total, done = eval_task.reset(int(eval_rng.integers(2**62))), 0.0, False
            while not done:
                o, r, term, trunc, _ = eval_task.step(to_task(sac.act(o, deterministic=True)))
                total += r
                done = term or trunc
            returns.append(total)
        return returns

    curve = LearningCurve(args, run, evaluate, 0)
    rng = np.random.default_rng(args.seed)
    obs = task.reset(int(rng.integers(2**62)))
    episode, ep_return, ep_len, stats = 0, 0.0, 0, {}
    start = time.perf_counter()
    last_log = (0, start)
    with progress_bar(args.steps, args.task) as bar:
        for step in range(1, args.steps + 1):
            unit = sac.random_action() if step <= args.learning_starts else sac.act(obs)
            next_obs, reward, terminated, truncated, _ = task.step(to_task(unit))
            if not (math.isfinite(reward) and np.all(np.isfinite(next_obs))):
                raise RuntimeError(f"{args.task} returned a non-finite reward or observation at step {step}")
            sac.observe(obs, unit, reward, next_obs, terminated)
            ep_return += reward
            ep_len += 1
            obs = next_obs
            if step > args.learning_starts:
                stats = sac.update()
            if terminated or truncated:
                episode += 1
                now = time.perf_counter()
                run.log(
                    {
                        "step": step,
                        "episode": episode,
                        "episode_return": ep_return,
                        "episode_length": ep_len,
                        "critic_loss": stats.get("critic_loss"),
                        "actor_loss": stats.get("actor_loss"),
                        "alpha": stats.get("alpha"),
                        "steps_per_s": (step - last_log[0]) / (now - last_log[1]),
                    }
                )
                last_log = (step, now)
                obs, ep_return, ep_len = task.reset(int(rng.integers(2**62))), 0.0, 0
            curve.after(sac, step, 1)
            bar.update(1)
    wall = time.perf_counter() - start - curve.seconds
    sac.save(str(run.path / "sac.ckpt"), with_buffer=False)
    return sac, evaluate, wall


def refuse_other_sizes(args, saved_hidden: list, source) -> None:
    if saved_hidden != list(args.hidden):
        raise SystemExit(
            f"train_sac: error: {source} holds networks with hidden sizes {saved_hidden}, "
            f"--hidden asks for {list(args.hidden)}; resume with the checkpoint's sizes"
        )


def main(argv=None) -> dict:
    return train(parse_args(argv))


def train(args: TrainSacConfig) -> dict:
    """The whole training run; returns the summary (also written to DIR/summary.json)."""
    check(args)
    settings = make_settings(args)
    config = Path(args.out) / "config.yaml"
    if args.resume and config.exists():  # refuse before the run directory is rewritten
        refuse_other_sizes(args, list(yaml.safe_load(config.read_text()).get("hidden", args.hidden)), config)
    run = RunDir(args.out, {"algorithm": "sac", **vars(args)}, PROGRESS_FIELDS, resume=args.resume)
    train = train_python_task if stepped_from_python(args) else train_cpp_task
    sac, evaluate, wall = train(args, run, settings)
    save_networks(sac, run.path)
    start = time.perf_counter()
    returns = evaluate(args.eval_episodes) if args.eval_episodes else []
    summary = {
        "task": args.task,
        "seed": args.seed,
        "eval_returns": list(map(float, returns)),
        "eval_return_mean": float(np.mean(returns)) if returns else None,
        "eval_return_std": float(np.std(returns)) if returns else None,
        "wall_s": wall,
        "eval_wall_s": time.perf_counter() - start,
        "env_steps": args.steps,
        "updates": int(sac.updates),
        "best": read_best(run.path / "best"),
        "updates_per_s": sac.updates / wall if wall > 0 else None,
    }
    run.finish(summary)
    rate = f" ({summary['updates_per_s']:.0f} updates/s)" if summary["updates_per_s"] else ""
    evaluation = (
        f"eval return {summary['eval_return_mean']:.1f} ± {summary['eval_return_std']:.1f} over "
        f"{len(returns)} episodes"
        if returns
        else "no evaluation"
    )
    print(f"{args.task} seed {args.seed}: {evaluation}; {args.steps} steps in {wall:.2f} s{rate}")
    return summary


if __name__ == "__main__":
    main()
