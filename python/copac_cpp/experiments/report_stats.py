"""The report's statistics: means with 95% intervals, Welch's t and Mann-Whitney U tests with Holm's
correction, and the recovery measures of a run.

Recovered fraction of a return R: (R - R_injured) / (R_healthy - R_injured), with the run's own
healthy and injured lines (undefined when the lesion costs nothing). Relative to the oracle bound:
(R - R_injured) / (R_oracle - R_injured), 1 when the run reaches what the electrodes allow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

RECOVERY_TARGET = 0.8


@dataclass(frozen=True)
class Interval:
    mean: float
    low: float  # the 95% interval (Student's t over the samples); equal to the mean when n = 1
    high: float
    n: int


def mean_ci(values, level: float = 0.95) -> Interval:
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if x.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    mean = float(x.mean())
    if x.size == 1:
        return Interval(mean, mean, mean, 1)
    half = float(stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size))
    return Interval(mean, mean - half, mean + half, int(x.size))


def welch(a, b) -> float:
    """Two-sided p-value of Welch's t-test (unequal variances); nan when a side has < 2 samples or
    both sides have no spread."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or b.size < 2 or (a.std() == 0 and b.std() == 0):
        return math.nan
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


def mann_whitney(a, b) -> float:
    """Two-sided p-value of the Mann-Whitney U test (scipy's choice: exact for small samples
    without ties)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 1 or b.size < 1:
        return math.nan
    return float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


def holm(pvalues) -> list[float]:
    """Holm's step-down adjustment of a family of p-values (nan entries stay nan and do not count)."""
    p = [float(v) for v in pvalues]
    finite = sorted((v, i) for i, v in enumerate(p) if math.isfinite(v))
    m, adjusted, running = len(finite), list(p), 0.0
    for rank, (v, i) in enumerate(finite):
        running = max(running, min(1.0, (m - rank) * v))
        adjusted[i] = running
    return adjusted


def stars(p: float) -> str:
    if not math.isfinite(p):
        return "n/a"
    return "***" if p < 0.001 else "**" if p < 0.01 else "*" if p < 0.05 else "n.s."


def fraction(value: float, injured: float, reference: float | None) -> float | None:
    """(value - injured) / (reference - injured); None without a reference or a deficit."""
    if reference is None or not math.isfinite(reference) or abs(reference - injured) < 1e-12:
        return None
    return (value - injured) / (reference - injured)


def episodes_to(fractions, target: float = RECOVERY_TARGET) -> int | None:
    """The first episode whose evaluation reached `target` of the deficit (0: before learning); None
    if none did within the run."""
    for episode, f in enumerate(fractions):
        if f is not None and f >= target:
            return episode
    return None
