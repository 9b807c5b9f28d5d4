"""MBPO's cost per real step in copac (bench/mbpo_bench) against the same shapes in torch, in one run.

The peer is written here for the comparison (no torch in the library): the MBPO coprocessor's
per-real-step work at the sizes of docs/spec.md §9 on Pendulum (obs 3, stimulation 2):
  - 40 SAC updates: twin critics and actor 512-512 ReLU, batch 256, Adam lr 3e-4, fixed alpha 0.2,
    targets Polyak-averaged every 4th update; the actor's loss back-propagates through the critics
    into the action only (the critics' weights take no gradient from it), as copac's update does;
  - 400 model rollouts at horizon 1: the actor samples an action for each start state, 5 elites
    of a 7 x 4 x 200 SiLU Gaussian ensemble predict 80 rows each (one batched product per layer);
  - the model fits, amortised: per-row costs of one training epoch (7 members, minibatches of
    256 per member, Gaussian NLL, Adam with weight decay 1e-5) and one hold-out pass, measured
    here at 4000 rows and scaled by the rows x epochs copac's fits went through in the same run.
Every figure is process CPU time (median of rounds), so other load slows both alike; torch runs
on one thread (TORCH_THREADS to change). Run in the peer environment (bench/setup_peers.sh):

    bench/.venv-peers/bin/python bench/mbpo_torch_peer.py build/cpp/bench/mbpo_bench [real steps]
"""

import os
import re
import subprocess
import sys
import time

import torch
from torch import nn

OBS, STIM, WIDTH, BATCH = 3, 2, 512, 256
UPDATES, ROLLOUTS, MEMBERS, ELITES, MODEL_WIDTH, MODEL_LAYERS = 40, 400, 7, 5, 200, 4
ROUNDS = 7


def cpu_seconds(fn) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


def median(values):
    return sorted(values)[len(values) // 2]


def mlp(inputs: int, outputs: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Linear(inputs, WIDTH), nn.ReLU(), nn.Linear(WIDTH, WIDTH), nn.ReLU(), nn.Linear(WIDTH, outputs)
    )


class Sac:
    """SAC with fixed alpha, the update MBPO runs 40 times per real step."""

    def __init__(self, buffer_rows: int = 100_000):
        self.actor = mlp(OBS, 2 * STIM)
        self.critics = [mlp(OBS + STIM, 1) for _ in range(2)]
        self.targets = [mlp(OBS + STIM, 1) for _ in range(2)]
        for target, critic in zip(self.targets, self.critics):
            target.load_state_dict(critic.state_dict())
            target.requires_grad_(False)
        self.critic_params = [p for c in self.critics for p in c.parameters()]
        self.target_params = [p for t in self.targets for p in t.parameters()]
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.critic_opt = torch.optim.Adam(self.critic_params, lr=3e-4)
        self.obs = torch.randn(buffer_rows, OBS)
        self.act = torch.rand(buffer_rows, STIM) * 2 - 1
        self.rew = torch.randn(buffer_rows, 1)
        self.next_obs = torch.randn(buffer_rows, OBS)
        self.not_done = torch.ones(buffer_rows, 1)
        self.updates = 0

    def sample(self, obs):
        mean, log_std = self.actor(obs).chunk(2, dim=-1)
        std = log_std.clamp(-20, 2).exp()
        u = mean + std * torch.randn_like(mean)
        action = torch.tanh(u)
        log_prob = (-0.5 * ((u - mean) / std) ** 2 - log_std.clamp(-20, 2) - 0.9189385).sum(-1, keepdim=True)
        return action, log_prob - torch.log1p(-action.pow(2) + 1e-6).sum(-1, keepdim=True)

    def update(self, alpha: float = 0.2, gamma: float = 0.99, tau: float = 0.005):
        idx = torch.randint(0, self.obs.shape[0], (BATCH,))
        obs, act, rew, next_obs, not_done = (
            self.obs[idx],
            self.act[idx],
            self.rew[idx],
            self.next_obs[idx],
            self.not_done[idx],
        )
        with torch.no_grad():
            next_act, next_log_prob = self.sample(next_obs)
            sa_next = torch.cat([next_obs, next_act], dim=1)
            soft_q = torch.min(self.targets[0](sa_next), self.targets[1](sa_next)) - alpha * next_log_prob
            y = rew + gamma * not_done * soft_q
        sa = torch.cat([obs, act], dim=1)
        critic_loss = sum(0.5 * (critic(sa) - y).pow(2).mean() for critic in self.critics)
        self.critic_opt.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_opt.step()

        action, log_prob = self.sample(obs)
        for critic in self.critics:
            critic.requires_grad_(False)
        sa_pi = torch.cat([obs, action], dim=1)
        actor_loss = (alpha * log_prob - torch.min(self.critics[0](sa_pi), self.critics[1](sa_pi))).mean()
        self.actor_opt.zero_grad(set_to_none=True)
        actor_loss.backward()
        self.actor_opt.step()
        for critic in self.critics:
            critic.requires_grad_(True)

        if self.updates % 4 == 0:
            with torch.no_grad():
                torch._foreach_mul_(self.target_params, 1 - tau)
                torch._foreach_add_(self.target_params, self.critic_params, alpha=tau)
        self.updates += 1


class Ensemble(nn.Module):
    """MEMBERS Gaussian MLPs as stacked weights: one batched product per layer for all members."""

    def __init__(self):
        super().__init__()
        sizes = [OBS + STIM] + [MODEL_WIDTH] * MODEL_LAYERS + [2 * (OBS + 1)]
        self.weights = nn.ParameterList(
            [nn.Parameter(torch.randn(MEMBERS, i, o) / i**0.5) for i, o in zip(sizes, sizes[1:])]
        )
        self.biases = nn.ParameterList([nn.Parameter(torch.zeros(MEMBERS, 1, o)) for o in sizes[1:]])
        self.max_logvar = nn.Parameter(torch.full((OBS + 1,), 0.5))
        self.min_logvar = nn.Parameter(torch.full((OBS + 1,), -10.0))

    def forward(self, x, members=None):  # x: [members, rows, in]
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            if members is not None:
                w, b = w[members], b[members]
            x = torch.baddbmm(b, x, w)
            if k < len(self.weights) - 1:
                x = nn.functional.silu(x)
        mean, raw = x.chunk(2, dim=-1)
        logvar = self.max_logvar - nn.functional.softplus(self.max_logvar - raw)
        logvar = self.min_logvar + nn.functional.softplus(logvar - self.min_logvar)
        return mean, logvar


def rollouts(sac: Sac, model: Ensemble, elites):
    with torch.no_grad():
        obs = sac.obs[torch.randint(0, sac.obs.shape[0], (ROLLOUTS,))]
        action, _ = sac.sample(obs)
        x = torch.cat([obs, action], dim=1).view(ELITES, ROLLOUTS // ELITES, OBS + STIM)
        mean, logvar = model(x, elites)
        draw = (mean + (0.5 * logvar).exp() * torch.randn_like(mean)).reshape(ROLLOUTS, OBS + 1)
        sac.next_obs[:ROLLOUTS] = obs + draw[:, :OBS]
        sac.rew[:ROLLOUTS] = draw[:, OBS:]


def fit_costs(rows: int = 4000):
    """CPU seconds per row of one training epoch and of one hold-out pass."""
    model = Ensemble()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-5)
    x, y = torch.randn(rows, OBS + STIM), torch.randn(rows, OBS + 1)

    def epoch():
        boot = torch.randint(0, rows, (MEMBERS, rows))
        for start in range(0, rows, 256):
            idx = boot[:, start : start + 256]
            mean, logvar = model(x[idx])
            loss = ((mean - y[idx]).pow(2) * (-logvar).exp() + logvar).mean(dim=(1, 2)).sum()
            loss = loss + 0.01 * (model.max_logvar.sum() - model.min_logvar.sum())
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()

    def holdout():
        with torch.no_grad():
            for start in range(0, rows, 256):
                mean, _ = model(x[start : start + 256].expand(MEMBERS, -1, -1))
                (mean - y[start : start + 256]).pow(2).mean(dim=(1, 2))

    epoch()
    train = median([cpu_seconds(epoch) for _ in range(3)]) / rows
    holdout()
    hold = median([cpu_seconds(holdout) for _ in range(3)]) / rows
    return train, hold


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    threads = int(os.environ.get("TORCH_THREADS", "1"))
    torch.set_num_threads(threads)
    budget = sys.argv[2] if len(sys.argv) > 2 else "5000"
    print(f"== copac: {sys.argv[1]} {budget}", flush=True)
    out = subprocess.run([sys.argv[1], budget], check=True, capture_output=True, text=True).stdout
    print(out, flush=True)
    result = dict((k, float(v)) for k, v in re.findall(r"(\w+)=([\d.]+)", out.split("RESULT", 1)[1].splitlines()[0]))

    print(f"== torch {torch.__version__}, {threads} thread(s), the same shapes (CPU time, median of {ROUNDS})")
    sac, model = Sac(), Ensemble()
    elites = torch.arange(ELITES)
    for _ in range(3):
        sac.update()
    rollouts(sac, model, elites)
    upd = median([cpu_seconds(lambda: [sac.update() for _ in range(UPDATES)]) for _ in range(ROUNDS)])
    roll = median([cpu_seconds(lambda: rollouts(sac, model, elites)) for _ in range(ROUNDS)])
    train_row, hold_row = fit_costs()
    fit = (train_row * result["train_row_epochs"] + hold_row * result["holdout_row_epochs"]) / result["budget"]
    ours = {
        "updates": result["updates_cpu_ms"] / 1e3,
        "rollouts": result["rollouts_cpu_ms"] / 1e3,
        "fits": result["fit_cpu_ms_per_step"] / 1e3,
    }
    theirs = {"updates": upd, "rollouts": roll, "fits": fit}
    print(f"{'per real step':22s} {'copac ms':>10s} {'torch ms':>10s} {'torch / copac':>14s}")
    for name in ours:
        print(f"{name:22s} {ours[name] * 1e3:10.1f} {theirs[name] * 1e3:10.1f} {theirs[name] / ours[name]:13.2f}x")
    total_ours, total_theirs = sum(ours.values()), sum(theirs.values())
    print(f"{'total':22s} {total_ours * 1e3:10.1f} {total_theirs * 1e3:10.1f} {total_theirs / total_ours:13.2f}x")


if __name__ == "__main__":
    main()
