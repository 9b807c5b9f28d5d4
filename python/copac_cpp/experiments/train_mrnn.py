"""Healthy modular RNN brains for the MyoSuite tasks (docs/spec.md §3.2) by imitation of the task's
world SAC policy: behaviour cloning on expert episodes, then DAgger rounds (the RNN drives,
the expert labels what it sees), each fitted by backpropagation through time.

    python -m copac_cpp.experiments.train_mrnn --task myoElbowPose1D6MRandom-v0 \
        --out runs/mrnn-elbow [--install models/mrnn]

Writes ``OUT/<task>.rnn``, ``OUT/progress.csv`` (round, epoch, loss, and the closed-loop return
on the selection seeds where it was measured) and ``OUT/summary.json`` with the healthy RNN's
return next to the expert's (deterministic episodes, same seeds).

Why the imitation loss alone misleads: the network cannot act on what it sees in the same step.
The observation enters AIP, AIP reaches only F5 and F5 reaches M1, whose rates the head reads,
so the action at step t depends on observations up to t - 2 (the world SAC policy with its
observation two steps late returns about a quarter of its undelayed return on the elbow). The
RNN therefore has to predict the expert's reaction, which it does well on the expert's own
smooth trajectories (low loss) and badly on the trajectories its own errors create: a brain with
a lower training loss may drive worse. So the brain kept is the one with the best closed-loop
return on held-out selection seeds (``--select-episodes``), measured during training, and the
data can be widened by noise on the expert's executed actions (``--expert-noise``, DART) and by
DAgger episodes in which the expert keeps the wheel with probability beta (``--beta``).
"""

from __future__ import annotations

import argparse
import pickle
import shutil
import time
from pathlib import Path

import numpy as np

import copac_cpp
from copac_cpp import assets, brains, task_table
from copac_cpp.delayed_observations import DelayedObservations, delayed_inputs
from copac_cpp.experiments.run_dir import RunDir

EVAL_SEED_BASE = 50_000
# the seeds the kept brain is chosen on: disjoint from training (0.., 1000 r..) and evaluation
SELECT_SEED_BASE = 40_000


class Expert:
    """The world SAC actor's deterministic action tanh(mean), in [-1, 1] units. With delay d > 0
    it is an actor trained on the task seen d steps late (train_sac --obs-delay d), which reads
    copac_cpp.delayed_observations' inputs instead of the observation."""

    def __init__(self, actor: copac_cpp.Mlp, act_dim: int, delay: int = 0):
        self.actor, self.act_dim, self.delay = actor, act_dim, delay

    def __call__(self, inputs: np.ndarray) -> np.ndarray:
        out = self.actor.forward(np.atleast_2d(inputs).astype(np.float32))
        return np.tanh(out[:, : self.act_dim])

    def label(self, obs_seqs: np.ndarray, act_seqs: np.ndarray) -> np.ndarray:
        """The expert's action at every step of episodes (observations and the actions executed
        on them, which a delayed expert also reads): (episodes, steps, act_dim)."""
        inputs = [delayed_inputs(o, a, self.delay) for o, a in zip(obs_seqs, act_seqs)]
        flat = np.concatenate(inputs)
        return self(flat).reshape(len(obs_seqs), obs_seqs.shape[1], self.act_dim)


def expert_episode(task, expert, seed, noise=0.0, rng=None, hold=1):
    """The expert drives; with noise > 0 its executed action is perturbed by N(0, noise^2) noise
    (clipped to [-1, 1]), redrawn every `hold` steps, so that the states it visits include the
    recoveries from errors (DART). Noise held over several steps moves the arm where i.i.d. noise,
    filtered by the muscles' activation dynamics, barely does. The labels are computed later from
    the episode, so they stay the clean expert's. Returns (observations, actions, return)."""
    seen = DelayedObservations(task, expert.delay)
    inputs, total, done = seen.reset(seed), 0.0, False
    offset = np.zeros(task.act_dim)
    while not done:
        action = expert(inputs)[0]
        if noise > 0:
            if len(seen.actions) % hold == 0:
                offset = noise * rng.standard_normal(task.act_dim)
            action = np.clip(action + offset, -1.0, 1.0)
        inputs, reward, terminated, truncated, _ = seen.step(action)
        total += reward
        done = terminated or truncated
    return np.array(seen.observations[:-1]), np.array(seen.actions), total


def rnn_episode(task_id, rnn, seed):
    """The RNN drives as the healthy brain of M-bar (no stimulation); returns the observations it
    saw and its return. This is the evaluation: the same path the stroke experiments run."""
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


def mixed_episode(task, rnn, expert, seed, beta, rng):
    """A DAgger episode in which each step's action is the expert's with probability beta and the
    RNN's otherwise. The RNN runs every step either way, so its state is the one it would have
    along these observations (the state BPTT reproduces); beta = 0 is rnn_episode's episode.
    Returns (observations, actions, return)."""
    brain = copac_cpp.StimulatedBrain.with_mrnn_brain(
        rnn, task.act_low, task.act_high, copac_cpp.ElectrodeLayout.preset("icml", 2), copac_cpp.EnvelopeSettings()
    )
    seen = DelayedObservations(task, expert.delay)
    inputs, total, done = seen.reset(seed), 0.0, False
    brain.reset(seed)
    zero = np.zeros(2)
    while not done:
        action = brain.act(seen.observations[-1], zero)[0]
        if beta > 0 and rng.random() < beta:
            action = expert(inputs)[0]
        inputs, reward, terminated, truncated, _ = seen.step(action)
        total += reward
        done = terminated or truncated
    return np.array(seen.observations[:-1]), np.array(seen.actions), total


def copy_rnn(rnn):
    """A copy through the RNN's file format: the kept brain must not move when training goes on."""
    return pickle.loads(pickle.dumps(rnn))


class Selector:
    """Keeps the brain with the best mean closed-loop return on the selection seeds."""

    def __init__(self, task_id, episodes):
        self.task_id, self.episodes = task_id, episodes
        self.best, self.best_return, self.where = None, -np.inf, None

    def __call__(self, rnn, round_index, epoch):
        ret = float(np.mean([rnn_episode(self.task_id, rnn, SELECT_SEED_BASE + e)[1] for e in range(self.episodes)]))
        if ret > self.best_return:
            self.best, self.best_return, self.where = copy_rnn(rnn), ret, (round_index, epoch)
        return ret


def fit(rnn, obs_seqs, act_seqs, expert, epochs, batch, rng, run, round_index, select=None, select_every=0):
    """BPTT on full-length sequences labelled by the expert; every select_every epochs (and after
    the last) the closed-loop return on the selection seeds is measured and the best brain kept."""
    steps = obs_seqs.shape[1]
    targets = expert.label(obs_seqs, act_seqs)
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
        row = {"round": round_index, "epoch": epoch, "loss": loss, "sequences": len(obs_seqs), "select_return": ""}
        if select is not None and select.episodes and ((epoch + 1) % select_every == 0 or epoch == epochs - 1):
            row["select_return"] = select(rnn, round_index, epoch)
            print(
                f"round {round_index} epoch {epoch}: loss {loss:.4f}, selection return {row['select_return']:.1f}",
                flush=True,
            )
        run.log(row)
    return loss


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description="Train a healthy modular RNN brain by imitation (BPTT + DAgger).")
    p.add_argument("--task", required=True, choices=task_table.ids(default_brain="mrnn"))
    p.add_argument("--expert", help="world SAC actor file (default: the packaged one)")
    p.add_argument(
        "--expert-delay",
        type=int,
        default=0,
        help="the --expert actor was trained on the task seen this many steps late (train_sac --obs-delay)",
    )
    p.add_argument("--expert-episodes", type=int, default=128)
    p.add_argument(
        "--expert-noise", type=float, default=0.0, help="DART: std of the noise on the expert's executed action"
    )
    p.add_argument("--noise-hold", type=int, default=1, help="steps each draw of the expert noise is held")
    p.add_argument("--dagger-rounds", type=int, default=1)
    p.add_argument("--dagger-episodes", type=int, default=32)
    p.add_argument(
        "--beta", type=float, default=0.0, help="DAgger round r: the expert drives a step with probability beta^r"
    )
    p.add_argument("--epochs", type=int, default=200, help="passes over the data per round")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--lr-decay", type=float, default=1.0, help="learning rate factor per DAgger round")
    p.add_argument(
        "--select-episodes",
        type=int,
        default=10,
        help="closed-loop episodes to choose the kept brain on (0: keep the last)",
    )
    p.add_argument("--select-every", type=int, default=20, help="epochs between closed-loop selections")
    p.add_argument("--input-module", default="AIP", choices=["AIP", "F5", "M1"], help="where the observation enters")
    p.add_argument(
        "--init",
        metavar="RNN",
        help="start from this .rnn brain (its input module too) instead of a new network, e.g. to go on "
        "with DAgger rounds; it is the first brain the selection measures",
    )
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True)
    p.add_argument("--install", metavar="DIR", help="copy the trained RNN to DIR/<task>.rnn")
    args = p.parse_args(argv)
    if args.expert_noise < 0 or args.select_episodes < 0:
        p.error("--expert-noise and --select-episodes should be >= 0")
    if not 0 <= args.beta <= 1:
        p.error(f"--beta should be in [0, 1], got {args.beta}")
    if args.select_every < 1 or args.noise_hold < 1:
        p.error("--select-every and --noise-hold should be >= 1")
    if args.expert_delay < 0 or (args.expert_delay and not args.expert):
        p.error("--expert-delay should be >= 0 and needs the --expert actor trained with that delay")

    task = copac_cpp.make_task(args.task)
    actor = copac_cpp.Mlp.load(args.expert) if args.expert else brains.world_actor(args.task)
    expert = Expert(actor, task.act_dim, args.expert_delay)
    expected = task.obs_dim + args.expert_delay * task.act_dim
    if actor.input_size != expected:
        p.error(
            f"the expert actor reads {actor.input_size} inputs; "
            f"with --expert-delay {args.expert_delay} it should read {expected}"
        )
    run = RunDir(
        args.out,
        {"experiment": "train_mrnn", **vars(args)},
        ["round", "epoch", "loss", "sequences", "select_return"],
    )
    rng = np.random.default_rng(args.seed)
    if args.init:
        rnn = copac_cpp.ModularRnn.load(args.init)
        if (rnn.obs_dim, rnn.act_dim) != (task.obs_dim, task.act_dim):
            p.error(
                f"--init {args.init} reads {rnn.obs_dim} and acts in {rnn.act_dim} dimensions; "
                f"{args.task} has {task.obs_dim} and {task.act_dim}"
            )
    else:
        rnn = copac_cpp.ModularRnn(task.obs_dim, task.act_dim, input_module=args.input_module, seed=args.seed)
    rnn.set_learning_rate(args.lr)
    select = Selector(args.task, args.select_episodes)
    if args.init and select.episodes:
        select(rnn, 0, -1)  # the kept brain is never worse than the start on the selection seeds
    start = time.perf_counter()
    dropped = 0

    # full-length episodes only: BPTT runs every sequence over the same number of steps
    def collect(episode_fn, count, base):
        """(observations, actions) of the full-length episodes, each (episodes, steps, dim)."""
        nonlocal dropped
        episodes = [episode_fn(base + i) for i in range(count)]
        full = [(o, a) for o, a, _ in episodes if len(o) == task.max_episode_steps]
        dropped += len(episodes) - len(full)
        return np.array([o for o, _ in full]), np.array([a for _, a in full])

    data, actions = collect(
        lambda s: expert_episode(task, expert, s, args.expert_noise, rng, args.noise_hold), args.expert_episodes, 0
    )
    loss = fit(rnn, data, actions, expert, args.epochs, args.batch, rng, run, 0, select, args.select_every)
    for r in range(1, args.dagger_rounds + 1):
        beta = args.beta**r
        visited, visited_actions = collect(
            lambda s: mixed_episode(task, rnn, expert, s, beta, rng), args.dagger_episodes, 1000 * r
        )
        if len(visited):
            data, actions = np.concatenate([data, visited]), np.concatenate([actions, visited_actions])
        rnn.set_learning_rate(args.lr * args.lr_decay**r)
        loss = fit(rnn, data, actions, expert, args.epochs, args.batch, rng, run, r, select, args.select_every)
        print(f"round {r}: {len(data)} sequences, loss {loss:.4f}", flush=True)
    train_wall = time.perf_counter() - start
    if select.best is not None:
        rnn = select.best

    rnn_returns = [rnn_episode(args.task, rnn, EVAL_SEED_BASE + e)[1] for e in range(args.eval_episodes)]
    expert_returns = [expert_episode(task, expert, EVAL_SEED_BASE + e)[2] for e in range(args.eval_episodes)]
    # a delayed expert's return is what a brain with that latency can reach; the packaged world
    # SAC policy's, acting at once, is the task's ceiling
    world = Expert(brains.world_actor(args.task), task.act_dim)
    world_returns = [expert_episode(task, world, EVAL_SEED_BASE + e)[2] for e in range(args.eval_episodes)]
    path = run.path / f"{args.task}.rnn"
    rnn.save(str(path))
    if args.install:
        Path(args.install).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, Path(args.install) / path.name)
    summary = {
        "task": args.task,
        "final_loss": loss,
        "sequences": int(len(data)),
        "dropped_short_episodes": dropped,
        "selected": None
        if select.where is None
        else {"round": select.where[0], "epoch": select.where[1], "return": select.best_return},
        "wall_s": train_wall,
        "healthy_rnn_return_mean": float(np.mean(rnn_returns)),
        "healthy_rnn_return_std": float(np.std(rnn_returns)),
        "world_sac_return_mean": float(np.mean(expert_returns)),
        "world_sac_return_std": float(np.std(expert_returns)),
        "expert_delay": args.expert_delay,
        "undelayed_world_sac_return_mean": float(np.mean(world_returns)),
        "undelayed_world_sac_return_std": float(np.std(world_returns)),
    }
    run.finish(summary)
    print(
        f"{args.task}: healthy modular RNN {summary['healthy_rnn_return_mean']:.1f} ± "
        f"{summary['healthy_rnn_return_std']:.1f}, world SAC policy {summary['world_sac_return_mean']:.1f} ± "
        f"{summary['world_sac_return_std']:.1f} seeing {args.expert_delay} steps late, undelayed "
        f"{summary['undelayed_world_sac_return_mean']:.1f} ({train_wall:.0f} s)"
    )
    return summary


if __name__ == "__main__":
    main()
