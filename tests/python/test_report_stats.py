"""The report's statistics on known inputs, and the claim verdicts on made-up studies."""

import math

import pytest

from copac_cpp.experiments import report_claims as claims
from copac_cpp.experiments import report_stats as rs
from copac_cpp.experiments.report_data import Run, Study


def test_holm_on_a_known_family():
    # sorted 0.005, 0.01, 0.03, 0.04 -> 4x, 3x, 2x, 1x with the running maximum: 0.02, 0.03, 0.06, 0.06
    assert rs.holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert rs.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])  # capped at 1
    adjusted = rs.holm([0.01, math.nan, 0.02])  # nan does not count in the family
    assert adjusted[0] == pytest.approx(0.02) and math.isnan(adjusted[1]) and adjusted[2] == pytest.approx(0.02)


def test_welch_and_mann_whitney_on_known_samples():
    # Welch: t = -3.1623, df = 3.448 (by hand); two-sided p = 0.04191 (R's t.test gives the same)
    assert rs.welch([1, 2, 3], [4, 5, 7]) == pytest.approx(0.041914, abs=1e-6)
    assert rs.welch([1, 2, 3], [3, 2, 1]) == pytest.approx(1.0)
    assert math.isnan(rs.welch([1], [2, 3]))
    # Mann-Whitney, exact: U = 0 is the most extreme of C(6,3) = 20 orderings, two-sided 2/20
    assert rs.mann_whitney([1, 2, 3], [4, 5, 6]) == pytest.approx(0.1)
    assert rs.mann_whitney([1, 1, 1], [1, 1, 1]) == pytest.approx(1.0)


def test_mean_interval_fraction_and_episodes_to_target():
    ci = rs.mean_ci([1.0, 2.0, 3.0])  # t(0.975, 2) = 4.302653, s / sqrt(3) = 0.57735
    assert (ci.mean, ci.n) == (2.0, 3) and ci.high - ci.mean == pytest.approx(4.302653 * 0.57735, rel=1e-5)
    assert rs.mean_ci([5.0]) == rs.Interval(5.0, 5.0, 5.0, 1)
    assert rs.mean_ci([None, 1.0, 3.0]).n == 2
    assert rs.fraction(-500.0, -1000.0, -100.0) == pytest.approx(500 / 900)
    assert rs.fraction(-500.0, -1000.0, -1000.0) is None  # no deficit
    assert rs.episodes_to([0.1, 0.5, 0.85, 0.7]) == 2 and rs.episodes_to([0.1, None]) is None
    assert rs.stars(0.0004) == "***" and rs.stars(0.2) == "n.s."


def made_up_study(task, method_fractions: dict, seeds=3, episodes=25) -> Study:
    """A study whose runs reach the given recovered fraction from episode 1 on (healthy 0, injured -100)."""
    study = Study(task, {})
    for method, f in method_fractions.items():
        for seed in range(seeds):
            value = -100 + 100 * (f + 0.01 * seed)
            summary = dict(
                eval_returns=[-100.0] + [value] * episodes,
                train_returns=[value] * episodes,
                healthy_return=0.0,
                injured_return=-100.0,
                eval_episodes=10,
            )
            study.runs.setdefault(method, {}).setdefault(0.5, []).append(
                Run(f"{task}/{method}/{seed}", summary, dict(seed=seed), "abc")
            )
    return study


def verdict(studies, name):
    return next(c for c in claims.check_claims(studies) if c.claim.startswith(name))


def test_claim_verdicts_follow_the_sweep():
    tasks = claims.runnable_tasks("copac")
    assert tasks == list(claims.copac_cpp.task_ids())  # CopAC runs on every task
    effective = "CopAC learns an effective policy"
    everywhere = [made_up_study(t, {"copac": 0.9, "copac-random": 0.5, "copac-no-qupdate": 0.8}) for t in tasks]
    assert verdict(everywhere, effective).verdict == "holds"
    assert verdict(everywhere[1:], effective).verdict == "undecided"  # a task missing
    one_fails = everywhere[1:] + [made_up_study(tasks[0], {"copac": 0.1})]
    result = verdict(one_fails, effective)
    assert result.verdict == "fails" and result.n == 3 * len(tasks)
    # a study shorter than 25 episodes cannot fail a claim about episode 25, but can hold "within 25"
    short_fail = everywhere[1:] + [made_up_study(tasks[0], {"copac": 0.1}, episodes=8)]
    assert verdict(short_fail, effective).verdict == "undecided"
    short_hold = everywhere[1:] + [made_up_study(tasks[0], {"copac": 0.9}, episodes=8)]
    assert verdict(short_hold, effective).verdict == "holds"
    # -Q max hurts most on the hand: the gap copac - copac-random is 0.4 everywhere, so not largest there
    assert verdict(everywhere, "-Q max").verdict == "fails"
    hand = claims.HAND
    bigger = [s if s.task != hand else made_up_study(hand, {"copac": 0.9, "copac-random": 0.1}) for s in everywhere]
    assert verdict(bigger, "-Q max").verdict == "holds"
    # a claim about a method this copac_cpp does not have stays undecided
    if "mbpo" not in claims.run.METHODS:
        assert verdict(everywhere, "MBPO beats SAC").verdict == "undecided"
