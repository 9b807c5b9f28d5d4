"""What M-hat costs when its task lives in Python (LunarLander's Box2D env, called back from C++)
against the C++ tasks' M-hat, measured in the same run.

    .venv/bin/python bench/model_mdp_python_vs_cpp.py [--episodes 10] [--repeats 3]

For each task, a CopAC agent (lesion 0.5, d = 2, the gradient search) learns f-hat from three
real episodes of the injured MLP brain; then its Q calibration phases after real episodes 4, 5
and 6 run `--episodes` M-hat episodes each (no warm-up, and no Q fit, so the time is M-hat's
rollout: the stimulation argmax, the M-hat step, the argmax at s' and the stored transition).
Prints the time per M-hat episode and per M-hat step (median over the phases and repeats; the
tasks take turns, so a shared machine's load falls on all of them), and
the bare task step from a Python loop; LunarLander's also through the C++ adapter M-hat steps
(bindings/python_task.h), which is the adapter's whole overhead. Swimmer-v4 is the C++ task of
LunarLander's size (8 observations, 2 actions, the same 32-32 critic, so the same searches).
Times are the process's CPU time (time.process_time), which a machine shared with other jobs
disturbs far less than wall time; everything measured runs on this one thread.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import copac_cpp
from copac_cpp import assets, brains
from copac_cpp.coprocessor import make_coprocessor_mdp
from copac_cpp.experiments.run import python_task_agent
from copac_cpp.tasks import PYTHON_TASK_IDS, GymnasiumTask, make_task

TASKS = ("LunarLander-v2", "Swimmer-v4", "Pendulum-v1")


def make_agent(task_id: str, episodes: int, seed: int):
    q1, q2 = brains.world_critics(task_id)
    s = copac_cpp.CopacSettings("copac")
    s.calibration_warmup_steps = 0
    s.calibration_episodes = episodes
    s.calibration_fit_period = 10**9  # no Q fit inside the measured phases
    envelope = copac_cpp.EnvelopeSettings()
    if task_id in PYTHON_TASK_IDS:
        model_task = make_task(task_id)
        return python_task_agent(model_task, 2, q1, q2, envelope, s, seed, model_task)
    return copac_cpp.CopacAgent(task_id, str(assets.model_root()), 2, q1, q2, envelope, s, seed)


def real_episode(mdp, agent, seed: int) -> None:
    """One real (M-bar) episode the agent learns from, stepped from Python for every task; the
    episode's end (and with it a calibration phase) is left to the caller."""
    obs = mdp.reset(seed)
    act_dim = len(mdp.task.act_low)
    while True:
        stim = agent.act(obs, True)
        next_obs, reward, terminated, truncated, info = mdp.step(stim)
        agent.observe(
            obs, info["applied_stimulation"], info["world_action"], reward, next_obs, terminated, truncated, act_dim
        )
        if terminated or truncated:
            return
        obs = next_obs


def calibration_rollouts(task_id: str, episodes: int, seed: int) -> list[tuple[float, int]]:
    """(seconds, M-hat steps) of the phases after real episodes 4, 5 and 6."""
    mdp, agent = make_coprocessor_mdp(task_id, "mlp", 0.5, 2, seed), make_agent(task_id, episodes, seed)
    phases = []
    for e in range(1, 7):
        real_episode(mdp, agent, 100 * seed + e)
        before = agent.counters["model_steps"]
        start = time.process_time()
        agent.end_episode()
        seconds = time.process_time() - start
        if e >= 4:
            phases.append((seconds, agent.counters["model_steps"] - before))
    return phases


class SeedLog(GymnasiumTask):
    """LunarLander keeping the reset seeds it is given, to replay an episode sequence exactly."""

    def __init__(self):
        super().__init__("LunarLander-v2")
        self.seeds = []

    def reset(self, seed):
        self.seeds.append(int(seed))
        return super().reset(seed)


def timed_steps(task, actions, reset_seeds) -> float:
    """Microseconds per step of `task` over `actions`, resetting with the next seed at each episode's end."""
    seeds = iter(reset_seeds)
    task.reset(next(seeds))
    start = time.process_time()
    for a in actions:
        if any(task.step(a)[2:4]):
            task.reset(next(seeds))
    return 1e6 * (time.process_time() - start) / len(actions)


def task_step_us(task_id: str, steps: int, repeats: int) -> tuple[float, float]:
    """Microseconds per task step from a Python loop, uniform random actions: for LunarLander called
    directly and through the C++ adapter M-hat uses (the same seeds and actions, so the same Box2D
    work), for a C++ task its binding (the second value is then None)."""
    rng = np.random.default_rng(0)
    if task_id not in PYTHON_TASK_IDS:
        task = make_task(task_id)
        actions = rng.uniform(task.act_low, task.act_high, (steps, len(task.act_low)))
        return statistics.median(timed_steps(task, actions, range(10**6)) for _ in range(repeats)), None
    f_hat = copac_cpp.Mlp([10, 16, 2], output="tanh", seed=1)  # only to build the M-hat that owns the adapter
    direct, adapted = [], []
    for _ in range(repeats):
        logged = SeedLog()
        through_cpp = copac_cpp.ModelMdp.for_python_task(logged, f_hat, copac_cpp.EnvelopeSettings()).task
        actions = rng.uniform(logged.act_low, logged.act_high, (steps, len(logged.act_low)))
        adapted.append(timed_steps(through_cpp, actions, range(10**6)))
        direct.append(timed_steps(SeedLog(), actions, list(logged.seeds)))
    return statistics.median(direct), statistics.median(adapted)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=10, help="M-hat episodes per calibration phase")
    p.add_argument("--repeats", type=int, default=3, help="agents per task (seeds 0..repeats-1)")
    p.add_argument("--steps", type=int, default=5000, help="task steps per timing of the bare task step")
    args = p.parse_args(argv)
    # the tasks take turns within each repeat, so that the load of a shared machine falls on all of them
    phases = {task_id: [] for task_id in TASKS}
    for seed in range(args.repeats):
        for task_id in TASKS:
            phases[task_id] += calibration_rollouts(task_id, args.episodes, seed)
    per_step, best, rows = {}, {}, []
    for task_id in TASKS:
        step_us = [1e6 * s / n for s, n in phases[task_id]]
        per_step[task_id], best[task_id] = statistics.median(step_us), min(step_us)
        episode_ms = statistics.median(1e3 * s / args.episodes for s, _ in phases[task_id])
        steps_per_episode = statistics.median(n / args.episodes for _, n in phases[task_id])
        rows.append(
            (task_id, episode_ms, steps_per_episode, per_step[task_id], best[task_id])
            + task_step_us(task_id, args.steps, args.repeats)
        )
    print(
        f"M-hat rollouts in Q calibration phases: {args.episodes} episodes per phase, 3 phases x {args.repeats} "
        "agents per task, medians, no Q fit; bare task steps from a Python loop, random actions; CPU time"
    )
    print(
        f"{'task':16s} {'critic':>7s} {'ms/episode':>11s} {'steps/ep':>9s} {'us/M-hat step':>14s} {'(min)':>7s} "
        f"{'task.step us':>13s} {'via C++ us':>11s}"
    )
    for task_id, episode_ms, steps, step_us, min_us, direct_us, adapted_us in rows:
        critic = "-".join(str(n) for n in brains.world_critics(task_id)[0].sizes[1:-1])
        via = f"{adapted_us:11.1f}" if adapted_us is not None else f"{'':11s}"
        print(
            f"{task_id:16s} {critic:>7s} {episode_ms:11.2f} {steps:9.0f} {step_us:14.1f} {min_us:7.1f} "
            f"{direct_us:13.1f} {via}"
        )
    lunar = rows[0]
    print(
        f"LunarLander's step through the C++ adapter costs {lunar[6] - lunar[5]:.1f} us more than called directly "
        f"({lunar[6] / lunar[5]:.2f}x); the Python task is {lunar[6] / lunar[3]:.0%} of its M-hat step"
    )
    for task_id in TASKS[1:]:
        print(
            f"per M-hat step, LunarLander-v2 (Python) / {task_id} (C++): "
            f"{per_step['LunarLander-v2'] / per_step[task_id]:.2f}x (median), "
            f"{best['LunarLander-v2'] / best[task_id]:.2f}x (min)"
        )


if __name__ == "__main__":
    main()
