"""The paper's claims (docs/spec.md §10, "Claims to test") checked against a sweep: a statistic, n and a
verdict for each.

A verdict is "holds", "fails" or "undecided". A claim about every task holds only when every task
the method can run on (run.check_args) was swept and holds; it fails as soon as one swept task
fails; otherwise it is undecided, as it is when a method it needs is absent. "Episode 25" is the
last evaluation of a run, or episode 25 of a longer one. Thresholds that turn a loose phrase into
a test ("barely", "about twice", "matches") are stated in each claim's criterion.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import copac_cpp
from copac_cpp.experiments import run
from copac_cpp.experiments.report_data import BAR_EPISODE, Study, claim_episode
from copac_cpp.experiments.report_stats import episodes_to, fraction, welch

ELBOW, HAND = "myoElbowPose1D6MRandom-v0", "myoHandReachFixed-v0"
ALPHA = 0.05
HOLDS, FAILS, UNDECIDED = "holds", "fails", "undecided"


@dataclass
class Claim:
    claim: str
    criterion: str
    statistic: str
    n: int
    verdict: str


# ----- per-run quantities at the claim episode


def final_returns(study: Study, method: str) -> list[float]:
    e = claim_episode(study)
    return [r.summary["eval_returns"][e] for r in study.all_runs(method)]


def final_fractions(study: Study, method: str) -> list[float]:
    e = claim_episode(study)
    values = [fraction(r.summary["eval_returns"][e], r.injured, r.healthy) for r in study.all_runs(method)]
    return [v for v in values if v is not None]


def train_means(study: Study, method: str) -> list[float]:
    e = claim_episode(study)
    return [statistics.mean(r.summary["train_returns"][:e]) for r in study.all_runs(method)]


def random_stimulation_fractions(study: Study) -> list[float]:
    """Uniform random stimulation's recovered fraction: copac-random collects with it, so its mean
    training return is that policy's return."""
    e = claim_episode(study)
    values = [
        fraction(statistics.mean(r.summary["train_returns"][:e]), r.injured, r.healthy)
        for r in study.all_runs("copac-random")
    ]
    return [v for v in values if v is not None]


def episodes_to_80(study: Study, method: str) -> list[int | None]:
    e = claim_episode(study)
    out = []
    for r in study.all_runs(method):
        fractions = [fraction(v, r.injured, r.healthy) for v in r.summary["eval_returns"][: e + 1]]
        if any(f is not None for f in fractions):
            out.append(episodes_to(fractions))
    return out


def runnable_tasks(method: str) -> list[str]:
    """The tasks a run of `method` accepts (none for a method run.py does not have)."""
    if method not in run.METHODS:
        return []
    tasks = []
    for task in copac_cpp.task_ids():
        try:
            run.check_args(run.RunConfig(task=task, method=method, out="-"))
            tasks.append(task)
        except ValueError:
            pass
    return tasks


def fmt(x: float | None, digits: int = 2) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def p_text(p: float) -> str:
    return "p n/a" if not math.isfinite(p) else f"p={p:.3g}"


# ----- aggregation


def too_short(study: Study) -> bool:
    """A study of fewer than 25 episodes cannot show what happens by episode 25."""
    return study.episodes() < BAR_EPISODE


def every_task(studies: dict, needs: tuple[str, ...], test, early_hold_counts: bool = False) -> tuple[str, str, int]:
    """`test(study) -> (verdict, text, n)` over the tasks where every method in `needs` runs. In a
    study shorter than 25 episodes a verdict is undecided, except a "holds" when early_hold_counts
    (a claim about "within 25 episodes" that holds sooner holds)."""
    missing = [m for m in needs if m not in run.METHODS]
    if missing:
        return UNDECIDED, f"{', '.join(missing)}: not a method of this copac_cpp (run.METHODS) yet", 0
    required = sorted(set.intersection(*(set(runnable_tasks(m)) for m in needs)))
    verdicts, texts, n = [], [], 0
    for task in required:
        study = studies.get(task)
        if study is None or any(not study.all_runs(m) for m in needs):
            verdicts.append(UNDECIDED)
            continue
        verdict, text, k = test(study)
        if too_short(study) and not (early_hold_counts and verdict == HOLDS):
            verdict, text = UNDECIDED, f"{text}, only {study.episodes()} episodes"
        verdicts.append(verdict)
        texts.append(f"{task}: {text} [{verdict}]")
        n += k
    swept = len(texts)
    if FAILS in verdicts:
        overall = FAILS
    elif verdicts and all(v == HOLDS for v in verdicts):
        overall = HOLDS
    else:
        overall = UNDECIDED
    texts.append(f"{swept} of {len(required)} tasks swept with {', '.join(needs)}")
    return overall, "; ".join(texts), n


def difference_claim(studies, task, better, worse, want_difference: bool) -> tuple[str, str, int]:
    """At one task: is `better` significantly above `worse` (want_difference) or not different?"""
    study = studies.get(task)
    if study is None or not study.all_runs(better) or not study.all_runs(worse):
        return UNDECIDED, f"{task}: needs {better} and {worse}", 0
    a, b = final_returns(study, better), final_returns(study, worse)
    p = welch(a, b)
    text = f"{task}: {better} {fmt(statistics.mean(a), 1)} vs {worse} {fmt(statistics.mean(b), 1)}, Welch {p_text(p)}"
    if too_short(study):
        return UNDECIDED, f"{text}, only {study.episodes()} episodes", len(a) + len(b)
    if not math.isfinite(p):
        return UNDECIDED, text, len(a) + len(b)
    different = p < ALPHA
    if want_difference:
        verdict = HOLDS if different and statistics.mean(a) > statistics.mean(b) else FAILS
    else:
        verdict = FAILS if different else HOLDS
    return verdict, text, len(a) + len(b)


def ranking_claim(studies, method_a, method_b, top_tasks: tuple[str, ...]) -> tuple[str, str, int]:
    """Is mean recovered fraction(a) - (b) at episode 25 largest at `top_tasks` among all tasks?"""
    required = sorted(set(runnable_tasks(method_a)) & set(runnable_tasks(method_b)))
    gaps, n = {}, 0
    for task in required:
        study = studies.get(task)
        if study and study.all_runs(method_a) and study.all_runs(method_b):
            fa, fb = final_fractions(study, method_a), final_fractions(study, method_b)
            if fa and fb:
                gaps[task] = statistics.mean(fa) - statistics.mean(fb)
                n += len(fa) + len(fb)
    text = "; ".join(
        [f"{t}: {g:+.2f}" for t, g in sorted(gaps.items(), key=lambda kv: -kv[1])]
        + [f"{len(gaps)} of {len(required)} tasks swept with {method_a} and {method_b}"]
    )
    if any(too_short(studies[t]) for t in gaps):
        return UNDECIDED, text + f"; fewer than {BAR_EPISODE} episodes", n
    if any(t not in gaps for t in top_tasks):
        return UNDECIDED, text, n
    others = [g for t, g in gaps.items() if t not in top_tasks]
    if others and max(others) >= min(gaps[t] for t in top_tasks):
        return FAILS, text, n
    return (HOLDS if len(gaps) == len(required) else UNDECIDED), text, n


# ----- the claims


def _effective(study):
    e = claim_episode(study)
    runs = [r for r in study.all_runs("copac") if abs(r.healthy - r.injured) > 1e-12]
    gains = [r.summary["eval_returns"][e] - r.injured for r in runs]
    fractions = final_fractions(study, "copac")
    if len(gains) < 2:
        return UNDECIDED, f"{len(gains)} injured runs", len(gains)
    from scipy import stats

    p = float(stats.ttest_1samp(gains, 0.0, alternative="greater").pvalue)
    mean_f = statistics.mean(fractions)
    verdict = HOLDS if p < ALPHA and mean_f >= 0.5 else FAILS
    return verdict, f"recovered {fmt(mean_f)}, one-sided t {p_text(p)}", len(gains)


def _sac_vs_random(study):
    sac, rnd = final_fractions(study, "sac"), random_stimulation_fractions(study)
    if not sac or not rnd:
        return UNDECIDED, "no injured runs", 0
    gap = statistics.mean(sac) - statistics.mean(rnd)
    return (
        (HOLDS if gap < 0.2 else FAILS),
        f"SAC {fmt(statistics.mean(sac))} vs random {fmt(statistics.mean(rnd))}",
        len(sac) + len(rnd),
    )


def _median_episodes(values, budget):
    """Median episodes to 80% with never-reached runs counted as beyond the budget; None if the
    median run never reached it."""
    ranked = sorted(budget + 1 if v is None else v for v in values)
    m = statistics.median(ranked) if ranked else None
    return None if m is None or m > budget else m


def _sac_twice(study):
    e = claim_episode(study)
    c, s = _median_episodes(episodes_to_80(study, "copac"), e), _median_episodes(episodes_to_80(study, "sac"), e)
    n = len(episodes_to_80(study, "copac")) + len(episodes_to_80(study, "sac"))
    if c is None or s is None:

        def shown(m):
            return f"> {e}" if m is None else f"{m:g}"

        return UNDECIDED, f"median episodes to 80%: CopAC {shown(c)}, SAC {shown(s)}", n
    ratio = s / max(c, 1)
    return (HOLDS if 1.5 <= ratio <= 3 else FAILS), f"SAC/CopAC episodes to 80% = {ratio:.2f}", n


def _mbpo_beats_sac(study):
    a, b = final_returns(study, "mbpo"), final_returns(study, "sac")
    p = welch(a, b)
    if not math.isfinite(p):
        return UNDECIDED, "Welch p n/a", len(a) + len(b)
    verdict = HOLDS if p < ALPHA and statistics.mean(a) > statistics.mean(b) else FAILS
    return (
        verdict,
        f"MBPO {fmt(statistics.mean(a), 1)} vs SAC {fmt(statistics.mean(b), 1)}, Welch {p_text(p)}",
        len(a) + len(b),
    )


def _training_highest(study):
    mine = train_means(study, "copac")
    best_other, p_other = None, math.nan
    for m in study.methods():
        if m == "copac":
            continue
        other = train_means(study, m)
        if best_other is None or statistics.mean(other) > best_other[1]:
            best_other, p_other = (m, statistics.mean(other)), welch(mine, other)
    if best_other is None:
        return UNDECIDED, "no other method", len(mine)
    text = f"CopAC {fmt(statistics.mean(mine), 1)} vs best other {best_other[0]} {fmt(best_other[1], 1)}"
    if statistics.mean(mine) >= best_other[1]:
        return HOLDS, text, len(mine)
    return (FAILS if p_other < ALPHA else UNDECIDED), text + f", Welch {p_text(p_other)}", len(mine)


def _efficiency(study):
    e = claim_episode(study)
    c = _median_episodes(episodes_to_80(study, "copac"), e)
    if c is None:
        return FAILS, f"CopAC's median run does not reach 80% within {e} episodes", len(study.all_runs("copac"))
    texts, verdicts = [], []
    for baseline in ("sac", "mbpo"):
        b = _median_episodes(episodes_to_80(study, baseline), e)
        if b is None:
            bound = (e + 1) / max(c, 1)
            texts.append(f"{baseline} > {bound:.1f}x (not reached)")
            verdicts.append(HOLDS if bound > 10 else UNDECIDED)
        else:
            ratio = b / max(c, 1)
            texts.append(f"{baseline} {ratio:.1f}x")
            verdicts.append(HOLDS if ratio > 10 else FAILS)
    verdict = FAILS if FAILS in verdicts else HOLDS if all(v == HOLDS for v in verdicts) else UNDECIDED
    return verdict, ", ".join(texts), len(study.all_runs("copac"))


def check_claims(studies: list[Study]) -> list[Claim]:
    by_task = {}
    for s in studies:  # one study per task: the one with the most runs
        if s.task not in by_task or _size(s) > _size(by_task[s.task]):
            by_task[s.task] = s

    def claim(text, criterion, result):
        verdict, statistic, n = result
        return Claim(text, criterion, statistic, n, verdict)

    return [
        claim(
            "CopAC learns an effective policy within 25 episodes in every task",
            "per task: episode-25 evaluation above the injured line (one-sided t-test over injured runs, "
            f"p < {ALPHA}) and mean recovered fraction >= 0.5",
            every_task(by_task, ("copac",), _effective, early_hold_counts=True),
        ),
        claim(
            "SAC barely beats random stimulation in that budget",
            "per task: SAC's episode-25 recovered fraction exceeds uniform random stimulation's "
            "(copac-random's training episodes) by less than 0.2",
            every_task(by_task, ("sac", "copac-random"), _sac_vs_random),
        ),
        claim(
            "SAC needs about twice CopAC's interactions when it gets there",
            "per task: median episodes to 80% recovery, SAC / CopAC in [1.5, 3] (undecided when the median "
            "SAC run does not get there within the budget)",
            every_task(by_task, ("copac", "sac"), _sac_twice),
        ),
        claim(
            "MBPO beats SAC",
            f"per task: MBPO's episode-25 evaluation above SAC's (Welch, p < {ALPHA})",
            every_task(by_task, ("mbpo", "sac"), _mbpo_beats_sac),
        ),
        claim(
            "MBPO matches CopAC on the elbow task and Pendulum",
            f"no significant difference at episode 25 on both (Welch, p >= {ALPHA})",
            _both(
                difference_claim(by_task, ELBOW, "copac", "mbpo", False),
                difference_claim(by_task, "Pendulum-v1", "copac", "mbpo", False),
            ),
        ),
        claim(
            "MBPO does not match CopAC on the 39-muscle hand",
            f"CopAC's episode-25 evaluation above MBPO's on the hand (Welch, p < {ALPHA})",
            difference_claim(by_task, HAND, "copac", "mbpo", True),
        ),
        claim(
            "CopAC's training reward is the highest",
            "per task: CopAC's mean training return is the highest of the swept methods (fails if another "
            f"is higher with Welch p < {ALPHA}); needs SAC and MBPO swept",
            every_task(by_task, ("copac", "sac", "mbpo"), _training_highest),
        ),
        claim(
            "-Q max (random collection) hurts most on the hand",
            "recovered fraction at episode 25, copac minus copac-random, is largest on the hand",
            ranking_claim(by_task, "copac", "copac-random", (HAND,)),
        ),
        claim(
            "Q updates matter most on Swimmer and Reacher",
            "recovered fraction at episode 25, copac minus copac-no-qupdate, is largest on Swimmer and Reacher",
            ranking_claim(by_task, "copac", "copac-no-qupdate", ("Swimmer-v4", "Reacher-v4")),
        ),
        claim(
            "More than 10x sample efficiency",
            "per task: median episodes to 80% recovery of SAC and MBPO over CopAC's > 10 (a baseline that "
            "does not get there gives a lower bound: budget / CopAC's)",
            every_task(by_task, ("copac", "sac", "mbpo"), _efficiency),
        ),
    ]


def _size(study: Study) -> int:
    return sum(len(study.all_runs(m)) for m in study.methods())


def _both(a, b):
    verdicts = (a[0], b[0])
    verdict = FAILS if FAILS in verdicts else HOLDS if verdicts == (HOLDS, HOLDS) else UNDECIDED
    return verdict, f"{a[1]}; {b[1]}", a[2] + b[2]
