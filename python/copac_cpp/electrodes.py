"""Electrode placements for the modular RNN brain: where K electrodes sit on the line of M1 units.

A layout (``copac_cpp.ElectrodeLayout``) is data: each electrode's weights over the 100 M1 units
(columns summing to 1) and the temporal kernel ``buffer += gain * W c; s = buffer;
buffer *= (1 - decay)``. The same electrodes also record: ``mdp.recorded_activity()`` is the
electrode-weighted M1 rates, an extension of the paper (which only stimulates).

Placements (``PLACEMENTS``):

- ``icml``: the preset of docs/spec.md §3.2, K = stim_dim electrodes of width 0.1 (one unit each; units 33 and
  67 for K = 2), decay 1. Fixed before the injury.
- ``bryan``: the preset of docs/spec.md §3.2, K = 16 evenly spaced electrodes of width 2.175, decay 0.3.
  Fixed before the injury.
- ``perilesional``: chosen after the injury, as a clinician who can see which cortex survived
  would: K of bryan's electrodes (width 2.175, decay 0.3) centred on surviving M1 units, spread
  evenly over them (see ``perilesional_layout``). Seeded. Uses the lesion mask, no patient steps.
- ``probe``: chosen after the injury from the patient's responses only: a probe protocol pulses
  candidate sites one at a time through the safety envelope and keeps the K sites whose pulses
  changed the observed world action most (see ``probe_layout``). Seeded. Its steps are patient
  steps: ``Placement.probe_steps`` says how many, and the runner counts them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from . import _core

PLACEMENTS = ("icml", "bryan", "perilesional", "probe")
# Bryan, Jiang & Rao's electrode: the width and temporal kernel of the "bryan" preset
BRYAN_SIGMA, BRYAN_DECAY = 2.175, 0.3
# An electrode whose weight on living units is below this fraction of its total reaches no
# living unit: a one-unit electrode of width 0.1 keeps tails of ~6e-8 (float rounding of a
# normalised column) on its neighbours, which a stimulation of 5 turns into a current of 3e-7.
SILENCED_TOLERANCE = 1e-6


@dataclass
class Placement:
    """An electrode layout and how it was chosen."""

    name: str
    layout: _core.ElectrodeLayout
    seed: int = 0
    probe_steps: int = 0  # patient (M-bar) steps the placement protocol used
    details: dict = field(default_factory=dict)


def check_placement(name: str) -> None:
    if name not in PLACEMENTS:
        raise ValueError(f"unknown electrode placement {name!r}; known placements: {', '.join(PLACEMENTS)}")


def preset_layout(name: str, stim_dim: int, n_units: int = 100) -> _core.ElectrodeLayout:
    """The ``icml`` or ``bryan`` preset as a layout (bit for bit the electrodes of docs/spec.md §3.2)."""
    if name not in ("icml", "bryan"):
        raise ValueError(f"unknown electrode preset {name!r}; presets: icml, bryan")
    return _core.ElectrodeLayout.preset(name, stim_dim, n_units)


def living_fraction(weights, unit_mask) -> np.ndarray:
    """Per electrode, the fraction of its weight on living units (weights: units x K; unit_mask:
    the brain's unit mask, whose first ``units`` entries are M1)."""
    weights = np.asarray(weights, dtype=np.float64)
    alive = np.asarray(unit_mask)[: weights.shape[0]] > 0
    return weights[alive].sum(axis=0) / weights.sum(axis=0)


def silenced_electrodes(weights, unit_mask, tolerance: float = SILENCED_TOLERANCE) -> list[int]:
    """The electrodes whose every unit weight lands on silenced units (up to ``tolerance`` of their
    weight, see SILENCED_TOLERANCE): their stimulation cannot reach the brain."""
    return [int(k) for k in np.nonzero(living_fraction(weights, unit_mask) < tolerance)[0]]


def perilesional_layout(
    unit_mask, k: int, seed: int, sigma: float = BRYAN_SIGMA, decay: float = BRYAN_DECAY, n_units: int = 100
) -> _core.ElectrodeLayout:
    """K Gaussian electrodes (width ``sigma``, kernel ``decay``) centred on surviving M1 units.

    The surviving units (unit_mask[:n_units] > 0), in line order, are split into K contiguous
    groups of near-equal size; electrode k is centred on a unit drawn uniformly from group k with
    ``numpy.random.default_rng(seed)``. The centres are thus spread evenly over what survived and
    each lies on a living unit; the electrode's spread still reaches neighbours, living or not.
    """
    alive = np.nonzero(np.asarray(unit_mask)[:n_units] > 0)[0]
    if k < 1:
        raise ValueError(f"the perilesional placement needs k >= 1 electrodes, got {k}")
    if len(alive) < k:
        raise ValueError(
            f"the perilesional placement of {k} electrodes needs at least {k} surviving M1 units; "
            f"{len(alive)} survive"
        )
    rng = np.random.default_rng(seed)
    centres = [float(rng.choice(group)) for group in np.array_split(alive, k)]
    return _core.ElectrodeLayout.gaussian(n_units, centres, sigma, 1.0, decay)


def probe_candidates(
    n_candidates: int, sigma: float = BRYAN_SIGMA, decay: float = BRYAN_DECAY, n_units: int = 100
) -> _core.ElectrodeLayout:
    """The probe's candidate sites: ``n_candidates`` electrodes evenly spaced over the whole M1 line
    (centres (j + 1) n / (C + 1)), placed without knowing the lesion."""
    if not 1 <= n_candidates <= n_units:
        raise ValueError(f"probe candidates should be in [1, {n_units}], got {n_candidates}")
    centres = [(j + 1) * n_units / (n_candidates + 1) for j in range(n_candidates)]
    return _core.ElectrodeLayout.gaussian(n_units, centres, sigma, 1.0, decay)


def probe_layout(
    make_mdp: Callable[[_core.ElectrodeLayout], object],
    k: int,
    seed: int,
    amplitude: float,
    candidates: int = 50,
    repeats: int = 2,
    period: int = 3,
    warmup: int = 25,
    min_separation: float = 0.0,
    sigma: float = BRYAN_SIGMA,
    decay: float = BRYAN_DECAY,
    first_episode_seed: int = 0,
    n_units: int = 100,
) -> Placement:
    """The K most responsive of ``candidates`` sites, found from stimulation and observed actions only.

    make_mdp(layout) builds the patient's M-bar (the injured brain behind its safety envelope)
    with the candidate layout (``probe_candidates``: evenly spaced, placed without knowing the
    lesion). The protocol steps it in episodes seeded ``first_episode_seed``,
    ``first_episode_seed + 1``, ... (continuing into the next episode when one ends, stopping
    mid-episode when done). After ``warmup`` unstimulated steps of each episode (the brain's
    start-up transient, whose action jumps would drown a pulse's), every ``period``-th step one
    candidate site receives a one-step pulse of ``±amplitude`` (sign at random), every other
    step no stimulation. Each site is pulsed ``repeats`` times, the sites in an order shuffled
    per round. All draws use ``numpy.random.default_rng(seed)``.

    A pulse's effect is the jump it makes in the world action against the trend of the two
    steps before it: the second difference a_t - 2 a_{t-1} + a_{t-2} (a pulse at t acts at t;
    the brain's own drift and the after-effects of earlier pulses are smooth, so they mostly
    cancel; over 100 pulses on the elbow at injury seed 1 it correlates 0.95 with the true
    one-step effect). A site's response is the mean absolute second difference per unit of
    stimulation, averaged over its pulses and the action's entries. The electrodes are the K sites with the largest
    responses, in line order, with the candidates' weights and kernel; ``min_separation`` > 0
    chooses them greedily at least that many units apart while enough remain (neighbouring
    candidates overlap; by default the probe keeps them, as neighbours of a responsive site tend
    to respond too). The response of a site depends on the brain's state, so a few pulses per
    site rank sites only roughly.

    Returns a Placement whose ``probe_steps`` is the number of M-bar steps taken, up to the last
    pulse: about candidates * repeats * period plus ``warmup`` steps per episode begun.
    ``details`` holds each candidate's centre and response, the chosen candidates and the
    episodes begun.
    """
    if not 1 <= k <= candidates:
        raise ValueError(f"the probe placement chooses k in [1, candidates = {candidates}] sites, got {k}")
    if repeats < 1:
        raise ValueError(f"probe repeats should be >= 1, got {repeats}")
    if period < 3:
        raise ValueError(
            f"the probe period should be >= 3 steps (a pulse needs two unpulsed steps before it), " f"got {period}"
        )
    if warmup < 2:
        raise ValueError(f"the probe warmup should be >= 2 steps (the trend before the first pulse), got {warmup}")
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"the probe amplitude should be positive and finite, got {amplitude}")
    layout = probe_candidates(candidates, sigma, decay, n_units)
    centres = np.array([(j + 1) * n_units / (candidates + 1) for j in range(candidates)])
    mdp = make_mdp(layout)
    rng = np.random.default_rng(seed)
    pending = [
        (int(site), float(rng.choice((-1.0, 1.0)))) for _ in range(repeats) for site in rng.permutation(candidates)
    ]
    pending.reverse()  # pop() from the end takes them in order
    responses = [[] for _ in range(candidates)]
    steps = episodes = 0
    while pending:
        mdp.reset(first_episode_seed + episodes)
        episodes += 1
        history, done, t = [], False, 0  # world actions of this episode
        while not done and pending:
            pulse = t >= warmup and (t - warmup) % period == 0
            stim = np.zeros(candidates)
            if pulse:
                site, sign = pending[-1]
                stim[site] = sign * amplitude
            _, _, terminated, truncated, info = mdp.step(stim)
            steps += 1
            action = np.asarray(info["world_action"], dtype=np.float64)
            if pulse:
                applied = abs(float(info["applied_stimulation"][site]))
                if applied == 0.0:
                    raise RuntimeError(
                        f"the safety envelope let no probe pulse through at step {steps} "
                        f"(charge budget spent?); the probe needs stimulation"
                    )
                jump = action - 2.0 * history[-1] + history[-2]
                responses[site].append(float(np.mean(np.abs(jump))) / applied)
                pending.pop()
            history.append(action)
            done = terminated or truncated
            t += 1
    score = np.array([np.mean(r) for r in responses])
    order = np.argsort(-score, kind="stable")
    chosen = []
    for j in order:  # greedy, at least min_separation apart
        if len(chosen) < k and all(abs(centres[j] - centres[i]) >= min_separation for i in chosen):
            chosen.append(int(j))
    for j in order:  # too few far enough apart: the best of the rest
        if len(chosen) < k and int(j) not in chosen:
            chosen.append(int(j))
    chosen = sorted(chosen)
    weights = np.asarray(layout.weights)[:, chosen]
    chosen_layout = _core.ElectrodeLayout(weights.astype(np.float32), layout.gain, layout.decay)
    return Placement(
        "probe",
        chosen_layout,
        seed,
        steps,
        dict(candidate_centres=centres.tolist(), responses=score.tolist(), chosen=chosen, episodes=episodes),
    )
