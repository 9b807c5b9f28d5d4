"""Healthy modular RNN brains for the MyoSuite tasks (docs/spec.md §3.2) by imitation of the task's
world SAC policy: behaviour cloning on expert episodes, then DAgger rounds (the RNN drives,
the expert labels what it sees), each fitted by backpropagation through time.

    python -m copac_cpp.experiments.train_mrnn --task myoElbowPose1D6MRandom-v0 \
        --out runs/mrnn-elbow [--install models/mrnn]

Writes ``OUT/<task>.rnn``, ``OUT/progress.csv`` (round, epoch, loss) and ``OUT/summary.json``
with the healthy RNN's return next to the expert's (deterministic episodes, same seeds).
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

import numpy as np

import copac_cpp
from copac_cpp import assets, brains, task_table
from copac_cpp.experiments.run_dir import RunDir

EVAL_SEED_BASE = 50_000


class Expert:
    """The world SAC actor's deterministic action tanh(mean), in [-1, 1] units."""

    def __init__(self, actor: copac_cpp.Mlp, act_dim: int):
        self.actor, self.act_dim = actor, act_dim

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        out = self.actor.forward(np.atleast_2d(obs).astype(np.float32))
        return np.tanh(out[:, : self.act_dim])


def expert_episode(task, expert, seed):
    obs, seqs, total, done = task.reset(seed), [], 0.0, False
    while not done:
        action = expert(obs)[0]
        seqs.append(obs)
        obs, reward, terminated, truncated, _ = task.step(action)
        total += reward
        done = terminated or truncated
    return np.array(seqs), total


def rnn_episode(task_id, rnn, seed):
    """The RNN drives (no stimulation); returns the observations it saw and its return."""
    mdp = copac_cpp.CoprocessorMdp.with_mrnn_brain(
        task_id,
        str(assets.model_root()),
        rnn,
        copac_cpp.ElectrodeSettings.preset("icml", 2),
        copac_cpp.EnvelopeSettings(),
    )
    obs, seqs, total, done = mdp.reset(seed), [], 0.0, False
    zero = np.zeros(2)
    while not done:
        seqs.append(obs)
        obs, reward, terminated, truncated, _ = mdp.step(zero)
        total += reward
        done = terminated or truncated
    return np.array(seqs), total


def fit(rnn, obs_seqs, expert, epochs, batch, rng, run, round_index):
    """BPTT on full-length sequences labelled by the expert."""
    steps = obs_seqs.shape[1]
    targets = expert(obs_seqs.reshape(-1, obs_seqs.shape[2])).reshape(len(obs_seqs), steps, -1)
    flat_obs = obs_seqs.reshape(len(obs_seqs), -1).astype(np.float32)
    flat_targets = targets.reshape(len(obs_seqs), -1).astype(np.float32)
    loss = float("nan")
    for epoch in range(epochs):
        order = rng.permutation(len(obs_seqs))
        losses = [
            rnn.train_sequences(flat_obs[idx], flat_targets[idx], steps)
            for idx in np.array_split(order, max(1, len(order) // batch))
        ]
        loss = float(np.mean(losses))
        run.log({"round": round_index, "epoch": epoch, "loss": loss, "sequences": len(obs_seqs)})
    return loss


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="Train a healthy modular RNN brain by imitation (BPTT + DAgger).")
    p.add_argument("--task", required=True, choices=task_table.ids(default_brain="mrnn"))
    p.add_argument("--expert", help="world SAC actor file (default: the packaged one)")
    p.add_argument("--expert-episodes", type=int, default=128)
    p.add_argument("--dagger-rounds", type=int, default=1)
    p.add_argument("--dagger-episodes", type=int, default=32)
    p.add_argument("--epochs", type=int, default=200, help="passes over the data per round")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True)
    p.add_argument("--install", metavar="DIR", help="copy the trained RNN to DIR/<task>.rnn")
    args = p.parse_args(argv)

    task = copac_cpp.make_task(args.task)
    actor = copac_cpp.Mlp.load(args.expert) if args.expert else brains.world_actor(args.task)
    expert = Expert(actor, task.act_dim)
    run = RunDir(args.out, {"experiment": "train_mrnn", **vars(args)}, ["round", "epoch", "loss", "sequences"])
    rng = np.random.default_rng(args.seed)
    rnn = copac_cpp.ModularRnn(task.obs_dim, task.act_dim, seed=args.seed)
    rnn.set_learning_rate(args.lr)
    start = time.perf_counter()

    # full-length episodes only: BPTT runs every sequence over the same number of steps
    def collect(episode_fn, count, base):
        seqs = [s for s, _ in (episode_fn(base + i) for i in range(count)) if len(s) == task.max_episode_steps]
        return np.array(seqs)

    data = collect(lambda s: expert_episode(task, expert, s), args.expert_episodes, 0)
    loss = fit(rnn, data, expert, args.epochs, args.batch, rng, run, 0)
    for r in range(1, args.dagger_rounds + 1):
        visited = collect(lambda s: rnn_episode(args.task, rnn, s), args.dagger_episodes, 1000 * r)
        if len(visited):
            data = np.concatenate([data, visited])
        loss = fit(rnn, data, expert, args.epochs, args.batch, rng, run, r)
        print(f"round {r}: {len(data)} sequences, loss {loss:.4f}", flush=True)
    train_wall = time.perf_counter() - start

    rnn_returns = [rnn_episode(args.task, rnn, EVAL_SEED_BASE + e)[1] for e in range(args.eval_episodes)]
    expert_returns = [expert_episode(task, expert, EVAL_SEED_BASE + e)[1] for e in range(args.eval_episodes)]
    path = run.path / f"{args.task}.rnn"
    rnn.save(str(path))
    if args.install:
        Path(args.install).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, Path(args.install) / path.name)
    summary = {
        "task": args.task,
        "final_loss": loss,
        "sequences": int(len(data)),
        "wall_s": train_wall,
        "healthy_rnn_return_mean": float(np.mean(rnn_returns)),
        "healthy_rnn_return_std": float(np.std(rnn_returns)),
        "world_sac_return_mean": float(np.mean(expert_returns)),
        "world_sac_return_std": float(np.std(expert_returns)),
    }
    run.finish(summary)
    print(
        f"{args.task}: healthy modular RNN {summary['healthy_rnn_return_mean']:.1f} ± "
        f"{summary['healthy_rnn_return_std']:.1f}, world SAC policy {summary['world_sac_return_mean']:.1f} ± "
        f"{summary['world_sac_return_std']:.1f} ({train_wall:.0f} s)"
    )
    return summary


if __name__ == "__main__":
    main()
