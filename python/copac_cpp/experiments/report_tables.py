"""The numbers of a report, per study: curves over episodes, the reference lines, the comparisons
at the last episode and the recovery measures; the figures and the tables both draw on these."""

from __future__ import annotations

import statistics
from dataclasses import dataclass

from copac_cpp.experiments.report_data import RobustnessGroup, Run, Study, claim_episode
from copac_cpp.experiments.report_stats import Interval, episodes_to, fraction, holm, mann_whitney, mean_ci, welch


def curve(runs: list[Run], key: str) -> list[Interval]:
    """Mean and 95% interval over runs at each index of summary[key] (eval_returns, train_returns)."""
    length = min(len(r.summary[key]) for r in runs)
    return [mean_ci([r.summary[key][i] for r in runs]) for i in range(length)]


@dataclass
class Lines:
    healthy: float
    injured: float
    oracle: float | None  # the oracle bound's mean, when every injury has one
    n: int  # distinct injuries


def injuries(runs: list[Run]) -> list[Run]:
    """One run per distinct patient (seed and injury and stimulation seeds): the lines are the patient's."""
    seen, out = set(), []
    for r in runs:
        key = (r.args["seed"], r.summary.get("injury_seed"), r.summary.get("stim_seed"))
        if key not in seen:
            seen.add(key)
            out.append(r)
    return out


def lines(study: Study, lesion: float) -> Lines:
    patients = injuries([r for m in study.methods() for r in study.runs[m].get(lesion, [])])
    oracles = [r.oracle_return for r in patients]
    return Lines(
        statistics.mean(r.healthy for r in patients),
        statistics.mean(r.injured for r in patients),
        statistics.mean(oracles) if oracles and all(o is not None for o in oracles) else None,
        len(patients),
    )


@dataclass
class Comparison:
    reference: str
    other: str
    reference_mean: float
    other_mean: float
    n_reference: int
    n_other: int
    welch: float
    welch_holm: float
    mann_whitney: float
    mann_whitney_holm: float


def reference_method(study: Study) -> str:
    return study.methods()[0]


def comparisons(study: Study) -> list[Comparison]:
    """The first method (run.METHODS' order) against each other one at the claim episode, every lesion
    pooled; Holm's correction over those comparisons, for each test separately."""
    methods = study.methods()
    e = claim_episode(study)
    final = {m: [r.summary["eval_returns"][e] for r in study.all_runs(m)] for m in methods}
    ref = methods[0]
    others = methods[1:]
    w = [welch(final[ref], final[m]) for m in others]
    u = [mann_whitney(final[ref], final[m]) for m in others]
    wh, uh = holm(w), holm(u)
    return [
        Comparison(
            ref,
            m,
            statistics.mean(final[ref]),
            statistics.mean(final[m]),
            len(final[ref]),
            len(final[m]),
            w[i],
            wh[i],
            u[i],
            uh[i],
        )
        for i, m in enumerate(others)
    ]


def final_by_method(study: Study) -> dict[str, list[float]]:
    e = claim_episode(study)
    return {m: [r.summary["eval_returns"][e] for r in study.all_runs(m)] for m in study.methods()}


@dataclass
class Recovery:
    method: str
    lesion: float
    recovered: Interval  # of the healthy deficit, at the claim episode
    of_oracle: Interval | None  # of the oracle's deficit, where the oracle ran
    to_80: list[int | None]  # episodes to 80% recovery per run (None: not within the run)


def recovery(study: Study) -> list[Recovery]:
    e = claim_episode(study)
    rows = []
    for m in study.methods():
        for lesion in sorted(study.runs[m]):
            runs = study.runs[m][lesion]
            rec = [fraction(r.summary["eval_returns"][e], r.injured, r.healthy) for r in runs]
            orc = [fraction(r.summary["eval_returns"][e], r.injured, r.oracle_return) for r in runs]
            to_80 = [
                episodes_to([fraction(v, r.injured, r.healthy) for v in r.summary["eval_returns"][: e + 1]])
                for r in runs
                if abs(r.healthy - r.injured) > 1e-12
            ]
            rows.append(
                Recovery(m, lesion, mean_ci(rec), mean_ci(orc) if any(v is not None for v in orc) else None, to_80)
            )
    return rows


def oracle_recovery(study: Study, lesion: float) -> Interval | None:
    """How much of the healthy deficit the oracle bound itself recovers at a lesion."""
    patients = injuries([r for m in study.methods() for r in study.runs[m].get(lesion, [])])
    values = [fraction(r.oracle_return, r.injured, r.healthy) for r in patients if r.oracle_return is not None]
    return mean_ci(values) if any(v is not None for v in values) else None


@dataclass
class RobustnessPoint:
    """One method at one lesion in one perturbed world, at the last online episode."""

    method: str
    lesion: float
    level: dict  # the world's perturbation ({}: nominal)
    scale: float  # the perturbed parameter's scale (1 for the nominal world)
    final: Interval  # evaluation return over seeds
    recovered: Interval  # of the healthy deficit (the healthy and injured lines in that world)
    lines: Lines  # that world's healthy, injured and oracle lines
    oracle_recovered: Interval | None  # the oracle bound's recovered fraction there, where it ran


def robustness(group: RobustnessGroup, parameter: str) -> list[RobustnessPoint]:
    """Each method, lesion and level of `group` that perturbs only `parameter` (or nothing), at
    the last online episode of the group's runs."""
    e = robustness_episode(group)
    points = []
    for level, study in group.levels:
        if set(level) - {parameter}:
            continue
        for m in study.methods():
            for lesion in sorted(study.runs[m]):
                runs = study.runs[m][lesion]
                values = [r.summary["eval_returns"][e] for r in runs]
                rec = [fraction(r.summary["eval_returns"][e], r.injured, r.healthy) for r in runs]
                points.append(
                    RobustnessPoint(
                        m,
                        lesion,
                        level,
                        level.get(parameter, 1.0),
                        mean_ci(values),
                        mean_ci(rec),
                        lines(study, lesion),
                        oracle_recovery(study, lesion),
                    )
                )
    return sorted(points, key=lambda p: (p.lesion, p.method, p.scale))


def robustness_episode(group: RobustnessGroup) -> int:
    return min(study.episodes() for _, study in group.levels)
