"""The offline world critic (docs/spec.md §8): CQL-SAC on healthy-brain rollouts.

    python -m copac_cpp.experiments.train_offline_q --task Pendulum-v1 --episodes 1000 \
        --steps 5000 --seed 0 --out runs/offline/Pendulum-v1 --install models/offline

1. Collects ``--episodes`` episodes of the task driven by the healthy brain, the packaged world
   SAC actor (``models/world/<task>/actor.mlp``). By default it acts with its own stochastic
   policy, a = tanh(mean + std * eps): the deterministic brain would put exactly one action in
   the data per state, leaving CQL nothing to compare its sampled actions with near the data;
   the sampled policy is the same healthy brain with its motor noise (``--deterministic`` records
   tanh(mean) instead). C++ tasks roll out in C++ (``copac_cpp.collect_rollouts``), LunarLander
   from Python.
2. Writes the dataset ``DIR/dataset.npz`` (n transitions, in episode order):

   ==============  ============  ==================================================================
   obs             float32 n×o   the observation the action was taken in
   action          float32 n×a   the brain's action in [-1, 1] units (the task's box rescaled)
   reward          float32 n     the task's reward
   next_obs        float32 n×o   the observation after the step
   terminated      bool n        a true end of the MDP (no bootstrap past it)
   truncated       bool n        the time limit ended the episode here
   episode_return  float64 e     per episode, the undiscounted return
   episode_length  int64 e       per episode, the number of transitions
   ==============  ============  ==================================================================

   (``--dataset PATH`` reuses such a file instead of collecting.)
3. Trains CQL-SAC in C++ (``copac_cpp.Cql``; docs/spec.md §8: actor and twin critics 256-256, lr 3e-4,
   gamma 0.99, tau 5e-3, automatic entropy, CQL(H) weight 1, temperature 1, 10 sampled actions
   per state from each of uniform, pi(s) and pi(s'), batch 512, gradient-norm clip 1) for
   ``--steps`` gradient steps and writes ``actor.mlp``, ``critic0.mlp``, ``critic1.mlp`` (the
   world critics' format and action convention: Q(s, a), a in [-1, 1] units).
4. Checks it: the offline actor's deterministic return on ``--eval-episodes`` episodes, and
   min(Q1, Q2)(s, a) on dataset states against their discounted Monte-Carlo return-to-go (the
   states with at least ``horizon`` steps left in their episode, so that the cut-off tail
   gamma^horizon is small; on shorter episodes the episodes' first steps), next to the world
   critic's value on the same pairs.

Writes ``config.yaml``, ``progress.csv`` (every 1000 steps: the loss terms, alpha, entropy, wall
seconds) and ``summary.json``; ``--install ROOT`` copies the three networks to ``ROOT/<task>/``.
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

import numpy as np

from copac_cpp import _core, brains
from copac_cpp.experiments.run_dir import RunDir
from copac_cpp.tasks import PYTHON_TASK_IDS, make_task

DATASET_FIELDS = ("obs", "action", "reward", "next_obs", "terminated", "truncated")
PROGRESS_FIELDS = ["steps", "td_loss", "logsumexp", "data_q", "critic_loss", "actor_loss", "alpha", "entropy", "wall_s"]


def python_rollouts(task, actor: _core.Mlp, episodes: int, sample_actions: bool, seed: int) -> dict:
    """collect_rollouts for a task stepped from Python (LunarLander): the same record."""
    rng = np.random.default_rng(seed)
    a_dim, low, high = task.act_dim, task.act_low, task.act_high
    rows = {k: [] for k in DATASET_FIELDS}
    returns, lengths = [], []
    for _ in range(episodes):
        obs, total, length = task.reset(int(rng.integers(2**63))), 0.0, 0
        while True:
            out = actor.forward(obs[None, :].astype(np.float32))[0]
            u = out[:a_dim].astype(np.float64)
            if sample_actions:
                u = u + np.exp(np.clip(out[a_dim:], -20.0, 2.0)) * rng.standard_normal(a_dim)
            a = np.tanh(u)
            next_obs, reward, terminated, truncated, _ = task.step(low + 0.5 * (a + 1.0) * (high - low))
            for k, v in zip(DATASET_FIELDS, (obs, a, reward, next_obs, terminated, truncated and not terminated)):
                rows[k].append(v)
            total += reward
            length += 1
            if terminated or truncated:
                break
            obs = next_obs
        returns.append(total)
        lengths.append(length)
    out = {k: np.asarray(rows[k]) for k in DATASET_FIELDS}
    return dict(out, episode_returns=returns, episode_lengths=lengths)


def collect(task_id: str, episodes: int, sample_actions: bool, seed: int) -> dict:
    """Healthy-brain rollouts as the dataset's arrays (dtypes as documented above)."""
    actor, task = brains.world_actor(task_id), make_task(task_id)
    if task_id in PYTHON_TASK_IDS:
        d = python_rollouts(task, actor, episodes, sample_actions, seed)
    else:
        d = _core.collect_rollouts(task, actor, episodes, sample_actions, seed)
    data = {
        k: np.asarray(d[k], dtype=np.bool_ if k in ("terminated", "truncated") else np.float32) for k in DATASET_FIELDS
    }
    data["episode_return"] = np.asarray(d["episode_returns"], dtype=np.float64)
    data["episode_length"] = np.asarray(d["episode_lengths"], dtype=np.int64)
    return data


def save_dataset(path: Path, data: dict) -> None:
    np.savez_compressed(path, **data)


def load_dataset(path: Path) -> dict:
    """A dataset.npz; ValueError naming the field if one is missing or malformed."""
    with np.load(path) as f:
        data = {k: f[k] for k in f.files}
    for k in DATASET_FIELDS + ("episode_length",):
        if k not in data:
            raise ValueError(f"{path}: dataset field {k!r} is missing (has {', '.join(sorted(data))})")
    n = len(data["obs"])
    for k in DATASET_FIELDS:
        if len(data[k]) != n:
            raise ValueError(f"{path}: {k} has {len(data[k])} rows, obs has {n}")
    if int(data["episode_length"].sum()) != n:
        raise ValueError(f"{path}: episode_length sums to {int(data['episode_length'].sum())}, not {n} transitions")
    return data


def returns_to_go(data: dict, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Per transition: the discounted return from it to its episode's end, and the steps left."""
    reward, n = data["reward"].astype(np.float64), len(data["reward"])
    g, left = np.zeros(n), np.zeros(n, dtype=np.int64)
    start = 0
    for length in data["episode_length"]:
        acc = 0.0
        for i in range(start + length - 1, start - 1, -1):
            acc = reward[i] + gamma * acc
            g[i], left[i] = acc, start + length - i
        start += length
    return g, left


def value_check(data: dict, q_offline, q_world, gamma: float, horizon: int = 300, max_states: int = 5000) -> dict:
    """min(Q1, Q2)(s, a) of the offline and the world critic against Monte-Carlo returns on dataset pairs."""
    g, left = returns_to_go(data, gamma)
    pick = np.flatnonzero(left >= horizon)
    basis = f">= {horizon} steps left"
    if pick.size == 0:  # short episodes (Pendulum 200, Reacher 50): their first steps
        pick = np.concatenate([[0], np.cumsum(data["episode_length"])[:-1]]).astype(np.int64)
        basis = "first step of each episode (the tail past the episode is cut off)"
    pick = pick[:: max(1, pick.size // max_states)][:max_states]
    obs, act = data["obs"][pick], data["action"][pick]
    out = dict(basis=basis, states=int(pick.size), mc_mean=float(g[pick].mean()))
    for name, q in (("offline", q_offline), ("world", q_world)):
        v = np.asarray(q(obs, act), dtype=np.float64)
        out[f"{name}_q_mean"] = float(v.mean())
        out[f"{name}_bias"] = float((v - g[pick]).mean())
        out[f"{name}_corr"] = float(np.corrcoef(v, g[pick])[0, 1]) if pick.size > 2 else float("nan")
    return out


def twin_min(critics):
    def q(obs, act):
        x = np.concatenate([obs, act], axis=1).astype(np.float32)
        return np.minimum(critics[0].forward(x)[:, 0], critics[1].forward(x)[:, 0])

    return q


def evaluate_actor(task_id: str, learner: _core.Cql, episodes: int, seed: int) -> list[float]:
    """Deterministic returns of the offline actor (tanh(mean), rescaled to the task's box)."""
    task = make_task(task_id)
    low, high = np.asarray(task.act_low), np.asarray(task.act_high)
    returns = []
    for i in range(episodes):
        obs, total = task.reset(2_000_000 + 1000 * seed + i), 0.0
        while True:
            a = learner.act(np.asarray(obs, dtype=np.float64))
            obs, reward, terminated, truncated, _ = task.step(low + 0.5 * (a + 1.0) * (high - low))
            total += reward
            if terminated or truncated:
                break
        returns.append(total)
    return returns


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", required=True)
    p.add_argument("--episodes", type=int, default=1000, help="healthy-brain episodes in the dataset")
    p.add_argument("--steps", type=int, default=5000, help="CQL gradient steps")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--deterministic", action="store_true", help="record tanh(mean) instead of sampled actions")
    p.add_argument("--dataset", default=None, help="use this dataset.npz instead of collecting")
    p.add_argument("--threads", type=int, default=1, choices=(1, 2), help="2: twin critics on two cores (bitwise)")
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument("--out", required=True)
    p.add_argument("--install", default=None, help="copy the networks to ROOT/<task>/ (e.g. models/offline)")
    return p


def main(argv=None) -> dict:
    args = build_parser().parse_args(argv)
    if args.episodes < 1 or args.steps < 1:
        raise ValueError("--episodes and --steps should be >= 1")
    out = Path(args.out)
    settings = _core.CqlSettings(seed=args.seed, threads=args.threads)
    run_dir = RunDir(out, dict(vars(args), cql=settings.as_dict()), PROGRESS_FIELDS)

    start = time.perf_counter()
    if args.dataset:
        data = load_dataset(Path(args.dataset))
    else:
        data = collect(args.task, args.episodes, not args.deterministic, args.seed)
        save_dataset(out / "dataset.npz", data)
    collect_s = time.perf_counter() - start
    n, obs_dim, act_dim = data["obs"].shape[0], data["obs"].shape[1], data["action"].shape[1]
    print(
        f"{args.task}: {len(data['episode_length'])} episodes, {n} transitions, behaviour return "
        f"{data['episode_return'].mean():.1f} +- {data['episode_return'].std():.1f} ({collect_s:.1f} s)"
    )

    learner = _core.Cql(obs_dim, act_dim, settings)
    learner.set_dataset(data["obs"], data["action"], data["reward"], data["next_obs"], data["terminated"])
    train_start, done = time.perf_counter(), 0
    while done < args.steps:
        chunk = min(1000, args.steps - done)
        stats = learner.train(chunk)
        done += chunk
        wall = time.perf_counter() - train_start
        run_dir.log(dict(steps=done, wall_s=round(wall, 2), **{k: stats[k] for k in PROGRESS_FIELDS[1:-1]}))
        print(
            f"  {done:6d} steps  td {stats['td_loss']:.3f}  lse-Q {stats['logsumexp'] - stats['data_q']:.3f}  "
            f"Q {stats['data_q']:.1f}  alpha {stats['alpha']:.3f}  ({wall:.0f} s)",
            flush=True,
        )
    train_s = time.perf_counter() - train_start

    actor, critics = learner.actor_net(), (learner.critic_net(0), learner.critic_net(1))
    for name, net in (("actor", actor), ("critic0", critics[0]), ("critic1", critics[1])):
        net.save(str(out / f"{name}.mlp"))
    returns = evaluate_actor(args.task, learner, args.eval_episodes, args.seed)
    check = value_check(data, twin_min(critics), twin_min(brains.world_critics(args.task)), 0.99)
    summary = dict(
        task=args.task,
        episodes=int(len(data["episode_length"])),
        transitions=int(n),
        sampled_actions=not args.deterministic and not args.dataset,
        behaviour_return_mean=float(data["episode_return"].mean()),
        behaviour_return_std=float(data["episode_return"].std()),
        steps=args.steps,
        collect_s=collect_s,
        train_s=train_s,
        s_per_1k_steps=1000 * train_s / args.steps,
        eval_return_mean=float(np.mean(returns)),
        eval_return_std=float(np.std(returns)),
        eval_returns=returns,
        value_check=check,
        final=stats,
    )
    run_dir.finish(summary)
    print(
        f"  offline actor: {summary['eval_return_mean']:.1f} +- {summary['eval_return_std']:.1f} "
        f"(behaviour {summary['behaviour_return_mean']:.1f}); {summary['s_per_1k_steps']:.1f} s per 1k steps"
    )
    print(
        f"  Q vs Monte Carlo on {check['states']} states ({check['basis']}): MC {check['mc_mean']:.1f}, "
        f"offline Q {check['offline_q_mean']:.1f} (corr {check['offline_corr']:.2f}), "
        f"world Q {check['world_q_mean']:.1f} (corr {check['world_corr']:.2f})"
    )
    if args.install:
        target = Path(args.install) / args.task
        target.mkdir(parents=True, exist_ok=True)
        for name in ("actor", "critic0", "critic1"):
            shutil.copyfile(out / f"{name}.mlp", target / f"{name}.mlp")
        print(f"  installed into {target}")
    return summary


if __name__ == "__main__":
    main()
