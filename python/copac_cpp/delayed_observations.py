"""A task seen late: the agent's observation is the one of `delay` steps ago followed by the
`delay` actions taken since (docs/spec.md §3.2). That is what a modular RNN can act on: its
observation enters AIP and its action is read from M1 two modules later, so its action at step t
depends on observations up to t - 2. Given the actions in flight the delayed task is Markov again,
so SAC can learn the best policy a brain with that latency can have, and the RNN can imitate it.
Before the episode has `delay` steps, the first observation and zero actions stand in.

A teacher for imitation also has to be predictable. SAC on the delayed task learns to chatter
(on the elbow, consecutive actions differ by 0.6 on average against the undelayed policy's 0.04):
the muscles filter it away, so the return does not suffer, but no brain can imitate it. An
action-rate cost during training, rate_cost * mean((a_t - a_{t-1})^2) in [-1, 1] units, taken off
the reward, makes it smooth; it is Markov here because a_{t-1} is in the view.
"""

from __future__ import annotations

import numpy as np


def delayed_inputs(obs_seq: np.ndarray, act_seq: np.ndarray, delay: int) -> np.ndarray:
    """What a delayed agent sees before each step of one episode: row t is obs_seq[max(t - delay,
    0)] followed by act_seq[t - delay .. t - 1] (zeros before the episode), where obs_seq[t] is the
    observation the step-t action act_seq[t] was taken on, in [-1, 1] units."""
    steps, act_dim = len(obs_seq), act_seq.shape[1]
    padded = np.concatenate([np.zeros((delay, act_dim)), act_seq[:steps]])
    seen = obs_seq[np.maximum(np.arange(steps) - delay, 0)]
    in_flight = np.stack([padded[t : t + delay].ravel() for t in range(steps)]) if delay else np.zeros((steps, 0))
    return np.concatenate([seen, in_flight], axis=1)


class DelayedObservations:
    """A task whose agent sees, at every step, delayed_inputs' row for that step. Actions go to
    the task unchanged; the reward is the task's, less the action-rate cost if one is given. The
    episode so far stays readable: ``observations`` (the task's own, the last one not yet seen by
    the agent) and ``actions`` (in [-1, 1] units of the task's box)."""

    def __init__(self, task, delay: int, rate_cost: float = 0.0):
        if delay < 0:
            raise ValueError(f"the observation delay should be >= 0 steps, got {delay}")
        if not rate_cost >= 0 or (rate_cost and not delay):
            raise ValueError(f"the action-rate cost should be >= 0 and needs a delay >= 1, got {rate_cost}")
        self.task, self.delay, self.rate_cost = task, delay, rate_cost
        self.obs_dim = task.obs_dim + delay * task.act_dim
        self.act_dim, self.act_low, self.act_high = task.act_dim, task.act_low, task.act_high
        self.max_episode_steps = task.max_episode_steps
        self.observations, self.actions = [], []

    def reset(self, seed: int) -> np.ndarray:
        self.observations, self.actions = [self.task.reset(seed)], []
        return self._view()

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        obs, reward, terminated, truncated, info = self.task.step(action)
        unit = 2.0 * (action - self.act_low) / (self.act_high - self.act_low) - 1.0
        if self.rate_cost and self.actions:
            reward -= self.rate_cost * float(np.mean((unit - self.actions[-1]) ** 2))
        self.actions.append(unit)
        self.observations.append(obs)
        return self._view(), reward, terminated, truncated, info

    def _view(self) -> np.ndarray:
        t, d = len(self.actions), self.delay
        in_flight = [np.zeros(self.act_dim)] * max(d - t, 0) + self.actions[max(t - d, 0) : t]
        return np.concatenate([self.observations[max(t - d, 0)], *in_flight])
