"""Which electrode placement reaches living cortex: per task, injury seed and placement, how much of
each electrode's weight lies on living M1 units and how much one step of its stimulation moves the
injured brain's world action.

    python -m copac_cpp.experiments.electrode_reach --tasks myoElbowPose1D6MRandom-v0 \
        myoHandReachFixed-v0 --lesion 0.5 --seeds 0 1 2 --placements icml bryan perilesional probe

The action change is measured with the true brain, from its own states: along ``--episodes``
unstimulated episodes of the injured brain (the runner's evaluation seeds), at every step t,
    effect_k = mean_j |f(s_t, o_t, A e_k)_j - f(s_t, o_t, 0)_j| / A
with f evaluated for one step from the brain state s_t (``brain_act_from``: nothing advances),
e_k electrode k alone, A the amplitude, j the action's entries (task units: muscle activations in
[0, 1]). Printed: the mean over steps and electrodes, and the smallest and largest electrode's.
K = ``--stim-dim`` (16) for bryan, perilesional and probe; icml uses ``--icml-stim-dim`` (2).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from copac_cpp import electrodes
from copac_cpp.coprocessor import make_coprocessor_mdp, place_electrodes
from copac_cpp.experiments.run import eval_seed
from copac_cpp.tasks import MYOSUITE_TASK_IDS


def one_step_effects(mdp, amplitudes, episodes: int, first_seed: int) -> dict:
    """Per amplitude, the per-electrode mean absolute action change per unit of stimulation."""
    d = mdp.stim_dim
    totals = {a: np.zeros(d) for a in amplitudes}
    steps = 0
    for episode in range(episodes):
        obs, done = mdp.reset(first_seed + episode), False
        while not done:
            state = mdp.get_brain_state()
            base = mdp.brain_act_from(state, obs, np.zeros(d))
            for a in amplitudes:
                for k in range(d):
                    stim = np.zeros(d)
                    stim[k] = a
                    totals[a][k] += np.mean(np.abs(mdp.brain_act_from(state, obs, stim) - base)) / a
            steps += 1
            obs, _, terminated, truncated, _ = mdp.step(np.zeros(d))
            done = terminated or truncated
    return {a: totals[a] / steps for a in amplitudes}


def measure(task: str, placement: str, lesion: float, seed: int, stim_dim: int, amplitudes, episodes: int) -> dict:
    chosen = place_electrodes(task, placement, lesion, stim_dim, seed)
    mdp = make_coprocessor_mdp(task, "mrnn", lesion, stim_dim, seed, chosen)
    state = mdp.brain_state()
    living = electrodes.living_fraction(state["electrode_weights"], state["unit_mask"])
    effects = one_step_effects(mdp, amplitudes, episodes, eval_seed(seed))
    return dict(
        task=task,
        placement=placement,
        lesion=lesion,
        seed=seed,
        electrodes=stim_dim,
        probe_steps=chosen.probe_steps,
        living_fraction=living.tolist(),
        silenced_electrodes=electrodes.silenced_electrodes(state["electrode_weights"], state["unit_mask"]),
        effect_per_unit={str(a): e.tolist() for a, e in effects.items()},
    )


def main(argv=None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=list(MYOSUITE_TASK_IDS))
    p.add_argument("--placements", nargs="+", default=list(electrodes.PLACEMENTS), choices=electrodes.PLACEMENTS)
    p.add_argument("--lesion", type=float, default=0.5)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--stim-dim", type=int, default=16, help="K for bryan, perilesional and probe")
    p.add_argument("--icml-stim-dim", type=int, default=2)
    p.add_argument("--amplitudes", type=float, nargs="+", default=[1.0, 5.0])
    p.add_argument("--episodes", type=int, default=2, help="unstimulated episodes whose states are measured")
    p.add_argument("--out", help="write the rows as JSON here")
    args = p.parse_args(argv)
    rows = []
    head = "".join(f"  effect/unit at c={a:g}: mean [min, max]" for a in args.amplitudes)
    print(f"{'task':27s} {'placement':12s} seed  K  probe  living fraction: mean [min, max]{head}")
    for task in args.tasks:
        for placement in args.placements:
            for seed in args.seeds:
                k = args.icml_stim_dim if placement == "icml" else args.stim_dim
                row = measure(task, placement, args.lesion, seed, k, args.amplitudes, args.episodes)
                rows.append(row)
                living = np.array(row["living_fraction"])
                line = (
                    f"{task:27s} {placement:12s} {seed:4d} {k:2d} {row['probe_steps']:6d}  "
                    f"{living.mean():.2f} [{living.min():.2f}, {living.max():.2f}]"
                )
                for a in args.amplitudes:
                    e = np.array(row["effect_per_unit"][str(a)])
                    line += f"      {e.mean():.4f} [{e.min():.4f}, {e.max():.4f}]"
                print(line, flush=True)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=1)
    return rows


if __name__ == "__main__":
    main()
