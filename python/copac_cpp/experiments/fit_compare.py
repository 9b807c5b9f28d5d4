"""f-hat's two fitters, Adam (docs/spec.md §5, the default) and Levenberg-Marquardt (Ceres), on the
same data and seeds.

    python -m copac_cpp.experiments.fit_compare --task Pendulum-v1 --seeds 0 1 2
    python -m copac_cpp.experiments.fit_compare --task myoElbowPose1D6MRandom-v0 --brain mrnn \\
        --electrodes bryan --stim-dim 16 --fitters adam --inputs obs obs+action obs+action+recorded

For each seed: the injured patient (lesion 0.5) is stepped for --episodes training episodes and
--test-episodes held-out episodes under uniformly random stimulation (what CopAC's f-hat sees
before its critic steers it; the safety envelope applies as always). Both fitters fit f-hat to the
first 5 and to all training episodes, each from the same initial weights (BrainModel seed). On
the held-out episodes the script reports

  held-out MSE: mean squared error of f-hat(s, c) against the world action the brain produced,
                in f-hat's [-1, 1] units;
  effect r:     Pearson correlation, over held-out steps and action dimensions, between the
                stimulation's predicted effect f-hat(s, c) - f-hat(s, 0) and its true effect
                f(s, c) - f(s, 0), the brain queried at its recorded state (brain_act_from);
  fit s:        wall time of the fit (one call, as CopAC makes it).

--inputs chooses what f-hat reads besides the stimulation (docs/spec.md §11.8): ``obs`` (the
paper's f-hat), and with ``+action`` the previous world action (zero at an episode's first step;
``run --model-previous-action``), with ``+recorded`` the electrodes' recording of M1 before the
step (a modular RNN brain; ``run --model-recorded``).

Prints a table and, with --out, writes it as JSON.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time

import numpy as np

from copac_cpp import _core
from copac_cpp.coprocessor import make_coprocessor_mdp, recorder

FITTERS = ("adam", "lm")
INPUTS = ("obs", "obs+action", "obs+recorded", "obs+action+recorded")  # what f-hat reads besides c


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True)
    p.add_argument("--brain", choices=tuple(_core.brain_names()), default="mlp")
    p.add_argument("--electrodes", default="icml", help="placement for the mrnn brain (e.g. bryan)")
    p.add_argument("--stim-dim", type=int, default=2)
    p.add_argument("--lesion", type=float, default=0.5)
    p.add_argument("--episodes", type=int, default=25, help="training episodes (f-hat's data)")
    p.add_argument("--early", type=int, default=5, help="also fit on the first this many episodes")
    p.add_argument("--test-episodes", type=int, default=5)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--fitters", nargs="+", choices=FITTERS, default=list(FITTERS))
    p.add_argument("--inputs", nargs="+", choices=INPUTS, default=["obs"], help="f-hat's inputs besides c")
    p.add_argument("--out", default=None, help="JSON file for the table")
    args = p.parse_args(argv)
    if args.early < 1 or args.early > args.episodes:
        p.error(f"--early should be in [1, --episodes], got {args.early}")
    return args


def collect(mdp, episodes: int, first_seed: int, rng, amplitude: float, counterfactual: bool):
    """Steps `episodes` episodes under uniform random stimulation; per episode a list of
    (obs, applied stimulation, world action[, action at zero stimulation from the same brain state,
    action at the applied one]), and per episode the electrodes' recording before each step (None
    for a brain that records nothing)."""
    out, recordings = [], []
    zero = np.zeros(mdp.stim_dim)
    record = recorder(mdp)
    for e in range(episodes):
        obs, rows, recorded = mdp.reset(first_seed + e), [], []
        while True:
            recorded.append(record())
            stim = rng.uniform(-amplitude, amplitude, mdp.stim_dim)
            state = mdp.get_brain_state() if counterfactual else None
            next_obs, _, terminated, truncated, info = mdp.step(stim)
            applied, action = np.asarray(info["applied_stimulation"]), np.asarray(info["world_action"])
            row = [np.asarray(obs), applied, action]
            if counterfactual:
                row.append(np.asarray(mdp.brain_act_from(state, obs, zero)))
                row.append(np.asarray(mdp.brain_act_from(state, obs, applied)))
            rows.append(row)
            obs = next_obs
            if terminated or truncated:
                break
        out.append(rows)
        recordings.append(recorded)
    return out, recordings


def model_states(episodes, recordings, inputs: str, low, high) -> np.ndarray:
    """f-hat's state input for every step, as the agent builds it: the observation, then with
    ``action`` in `inputs` the world action of the step before in [-1, 1] units (zero at an
    episode's first step), then with ``recorded`` the electrodes' recording before the step."""
    parts = inputs.split("+")
    states = []
    for ep, recorded in zip(episodes, recordings):
        previous = np.zeros(len(low))
        for r, rec in zip(ep, recorded):
            state = [np.asarray(r[0])]
            if "action" in parts:
                state.append(previous)
            if "recorded" in parts:
                state.append(np.asarray(rec))
            states.append(np.concatenate(state))
            previous = 2.0 * (np.asarray(r[2]) - low) / (high - low) - 1.0
    return np.array(states)


def evaluate(net, test, test_recordings, low, high, inputs: str) -> tuple[float, float]:
    obs = model_states(test, test_recordings, inputs, low, high)
    stim = np.array([r[1] for ep in test for r in ep])
    unit = lambda a: 2.0 * (np.asarray(a) - low) / (high - low) - 1.0  # noqa: E731
    target = unit([r[2] for ep in test for r in ep])
    predicted = np.asarray(net.forward(np.hstack([obs, stim])))
    at_zero = np.asarray(net.forward(np.hstack([obs, np.zeros_like(stim)])))
    true_effect = unit([r[4] for ep in test for r in ep]) - unit([r[3] for ep in test for r in ep])
    mse = float(np.mean((predicted - target) ** 2))
    pred_effect = (predicted - at_zero).ravel()
    true_effect = true_effect.ravel()
    r = (
        float(np.corrcoef(pred_effect, true_effect)[0, 1])
        if np.std(true_effect) > 0 and np.std(pred_effect) > 0
        else float("nan")
    )
    return mse, r


def compare(args) -> list[dict]:
    rows = []
    for seed in args.seeds:
        mdp = make_coprocessor_mdp(
            args.task,
            args.brain,
            args.lesion,
            args.stim_dim,
            seed,
            electrodes=args.electrodes if args.brain == "mrnn" else "icml",
        )
        amplitude = _core.EnvelopeSettings().amplitude
        rng = np.random.default_rng(seed)
        train, train_rec = collect(mdp, args.episodes, 7_000_000 + 1000 * seed, rng, amplitude, counterfactual=False)
        test, test_rec = collect(mdp, args.test_episodes, 8_000_000 + 1000 * seed, rng, amplitude, counterfactual=True)
        low, high = np.asarray(mdp.task.act_low), np.asarray(mdp.task.act_high)
        for episodes, fitter, inputs in itertools.product(
            sorted({args.early, args.episodes}), args.fitters, args.inputs
        ):
            data = [r for ep in train[:episodes] for r in ep]
            states = model_states(train[:episodes], train_rec, inputs, low, high)
            model = _core.BrainModel(
                mdp.task.obs_dim,
                args.stim_dim,
                low,
                high,
                seed=seed,
                fitter=fitter,
                previous_action="action" in inputs.split("+"),
                recorded="recorded" in inputs.split("+"),
            )
            for state, (_, stim, action) in zip(states, data):
                model.add(state, stim, action)
            start = time.perf_counter()
            iterations, loss = model.fit()
            wall = time.perf_counter() - start
            mse, r = evaluate(model.net, test, test_rec, low, high, inputs)
            row = dict(
                task=args.task,
                seed=seed,
                episodes=episodes,
                transitions=len(data),
                fitter=fitter,
                inputs=inputs,
                iterations=iterations,
                train_loss=loss,
                heldout_mse=mse,
                effect_r=r,
                fit_s=wall,
            )
            if fitter == "lm":
                report = model.last_lm_report
                row.update(converged=report["converged"], termination=report["termination"])
            rows.append(row)
            print(
                f"{args.task} seed {seed} ep {episodes:>2} ({len(data):>5} transitions) {fitter:>4} {inputs}: "
                f"held-out MSE {mse:.5f}  effect r {r:.3f}  fit {wall:7.2f} s  "
                f"({iterations} {'iterations' if fitter == 'lm' else 'epochs'})",
                flush=True,
            )
    return rows


def summarise(rows: list[dict]) -> None:
    print("\nmean over seeds:")
    keys = sorted({(r["episodes"], r["fitter"], r["inputs"]) for r in rows})
    for episodes, fitter, inputs in keys:
        sel = [r for r in rows if (r["episodes"], r["fitter"], r["inputs"]) == (episodes, fitter, inputs)]
        mse = np.mean([r["heldout_mse"] for r in sel])
        print(
            f"  ep {episodes:>2} {fitter:>4} {inputs:>10}: held-out MSE {mse:.5f}  "
            f"effect r {np.nanmean([r['effect_r'] for r in sel]):.3f}  fit {np.mean([r['fit_s'] for r in sel]):.2f} s"
            f"  (n={len(sel)})"
        )


def main(argv=None) -> None:
    args = parse_args(argv)
    rows = compare(args)
    summarise(rows)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
