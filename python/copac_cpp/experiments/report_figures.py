"""The report's figures (PNG), one function per figure; each carries the commit and the command.

Every figure draws numbers from report_tables; none computes a statistic of its own.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from copac_cpp.experiments import report_tables as tables  # noqa: E402
from copac_cpp.experiments.report_data import (  # noqa: E402
    RobustnessGroup,
    SeedGroup,
    Study,
    claim_episode,
    ordered_methods,
)
from copac_cpp.experiments.report_stats import RECOVERY_TARGET, mean_ci, stars  # noqa: E402

DPI = 110


def colours(methods: list[str]) -> dict[str, str]:
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {m: cycle[i % len(cycle)] for i, m in enumerate(methods)}


def _wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width))


def _footer(fig, provenance: str) -> float:
    """Writes the provenance along the bottom; returns the fraction of the height it takes."""
    width = max(60, int(fig.get_figwidth() * 17))  # characters of 6 pt text that fit across the figure
    lines = textwrap.wrap(provenance, width)
    fig.text(0.005, 0.005, "\n".join(lines), fontsize=6, color="dimgray", ha="left", va="bottom")
    return max(0.05, (8.5 * len(lines) + 6) / (72 * fig.get_figheight()))


def _save(fig, path: Path, provenance: str) -> Path:
    bottom = _footer(fig, provenance)
    fig.tight_layout(rect=(0, bottom, 1, 1))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _panels(n: int):
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.4 * rows + 0.5), squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    return fig, list(axes.flat[:n])


def per_episode(study: Study, key: str, path: Path, provenance: str) -> Path:
    """Evaluation (key "eval_returns", episodes 0..E) or training return (key "train_returns",
    episodes 1..E) per episode, one panel per lesion: each method's mean and 95% interval over
    seeds, with the healthy, injured and (where it ran) oracle lines."""
    lesions, methods = study.lesions(), study.methods()
    colour = colours(methods)
    fig, axes = _panels(len(lesions))
    for ax, lesion in zip(axes, lesions):
        for m in methods:
            runs = study.runs[m].get(lesion)
            if not runs:
                continue
            c = tables.curve(runs, key)
            x = list(range(len(c))) if key == "eval_returns" else list(range(1, len(c) + 1))
            ax.plot(x, [i.mean for i in c], color=colour[m], label=f"{m} (n={c[0].n})", lw=1.5)
            ax.fill_between(x, [i.low for i in c], [i.high for i in c], color=colour[m], alpha=0.18, lw=0)
        ln = tables.lines(study, lesion)
        ax.axhline(ln.healthy, color="black", ls="--", lw=1, label="healthy")
        ax.axhline(ln.injured, color="gray", ls=":", lw=1.2, label="injured, no stimulation")
        if ln.oracle is not None:
            ax.axhline(ln.oracle, color="darkred", ls="-.", lw=1, label="oracle bound")
        ax.set_title(f"lesion {lesion:g}", fontsize=10)
        ax.set_xlabel("online episode")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel("evaluation return" if key == "eval_returns" else "training return")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="best")
    what = "Evaluation" if key == "eval_returns" else "Training"
    fig.suptitle(
        _wrap(
            f"{study.title}: {what.lower()} return per episode (mean, 95% interval over seeds)",
            50 * min(len(lesions), 3),
        ),
        fontsize=11,
    )
    return _save(fig, path, provenance)


def _bracket(ax, x1, x2, y, height, text):
    ax.plot([x1, x1, x2, x2], [y, y + height, y + height, y], color="black", lw=0.9)
    ax.text((x1 + x2) / 2, y + height, text, ha="center", va="bottom", fontsize=7)


def bars(study: Study, path: Path, provenance: str) -> Path:
    """Evaluation return at episode 25 (or the last), every lesion pooled: mean and 95% interval per
    method, the runs as dots, the pooled healthy and injured lines, and brackets from the first
    method to each other one labelled with Welch's t-test and the Mann-Whitney U test, both
    Holm-corrected. Returns are often negative, so the bars rise from the axis' floor, not from 0."""
    methods = study.methods()
    colour = colours(methods)
    final = tables.final_by_method(study)
    cis = {m: mean_ci(final[m]) for m in methods}
    pooled = [tables.lines(study, p) for p in study.lesions()]
    healthy = sum(ln.healthy * ln.n for ln in pooled) / sum(ln.n for ln in pooled)
    injured = sum(ln.injured * ln.n for ln in pooled) / sum(ln.n for ln in pooled)
    values = [v for m in methods for v in final[m]] + [cis[m].low for m in methods] + [healthy, injured]
    tops = [max(cis[m].high, *final[m]) for m in methods]
    span = (max(values + tops) - min(values)) or 1.0
    floor = min(values) - 0.08 * span
    fig, ax = plt.subplots(figsize=(max(7.0, 1.5 * len(methods) + 3.5), 4.8))
    for i, m in enumerate(methods):
        ci = cis[m]
        ax.bar(i, ci.mean - floor, bottom=floor, color=colour[m], alpha=0.75, width=0.65)
        ax.errorbar(i, ci.mean, yerr=[[ci.mean - ci.low], [ci.high - ci.mean]], color="black", capsize=4, lw=1)
        ax.scatter([i + 0.18] * len(final[m]), final[m], s=8, color="black", zorder=3)
    ax.axhline(healthy, color="black", ls="--", lw=1, label="healthy (pooled)")
    ax.axhline(injured, color="gray", ls=":", lw=1.2, label="injured, no stimulation (pooled)")
    y = max(tops + [healthy]) + 0.05 * span
    for comp in tables.comparisons(study):
        j = methods.index(comp.other)
        _bracket(
            ax,
            0,
            j,
            y,
            0.03 * span,
            f"t p={comp.welch_holm:.2g} {stars(comp.welch_holm)} | U p={comp.mann_whitney_holm:.2g} "
            f"{stars(comp.mann_whitney_holm)}",
        )
        y += 0.12 * span
    ax.set_ylim(floor, y + 0.05 * span)
    ax.set_xticks(range(len(methods)), methods, rotation=15, fontsize=8)
    ax.set_ylabel(f"evaluation return at episode {claim_episode(study)}")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    lesions = ", ".join(f"{p:g}" for p in study.lesions())
    ax.set_title(
        _wrap(
            f"{study.title}: episode {claim_episode(study)}, lesions {lesions} pooled. Brackets: "
            "Welch's t-test (t) and Mann-Whitney U (U), two-sided, Holm-corrected over the "
            f"{len(methods) - 1} comparisons with {methods[0]}",
            95,
        ),
        fontsize=8,
    )
    return _save(fig, path, provenance)


FRACTION_VIEW = (-1.0, 1.6)  # a wide interval (two seeds, say) would otherwise flatten every curve


def _clip(ax) -> str:
    """Limits a fraction axis to FRACTION_VIEW when the data reach past it; says so in the title."""
    low, high = ax.get_ylim()
    if low >= FRACTION_VIEW[0] and high <= FRACTION_VIEW[1]:
        return ""
    ax.set_ylim(max(low, FRACTION_VIEW[0]), min(high, FRACTION_VIEW[1]))
    return f"\n(axis clipped to [{FRACTION_VIEW[0]:g}, {FRACTION_VIEW[1]:g}]; the table has the full intervals)"


def recovery(study: Study, path: Path, provenance: str) -> Path:
    """Recovered fraction at episode 25 against lesion (lesion 0 has no deficit to recover), and the
    recovery relative to the oracle bound where it ran."""
    rows = [r for r in tables.recovery(study) if r.recovered.n > 0]
    methods = [m for m in study.methods() if any(r.method == m for r in rows)]
    colour = colours(study.methods())
    with_oracle = any(r.of_oracle is not None and r.of_oracle.n > 0 for r in rows)
    fig, axes = plt.subplots(1, 2 if with_oracle else 1, figsize=(11 if with_oracle else 6, 4.2), squeeze=False)
    ax = axes[0][0]
    for k, m in enumerate(methods):
        mine = [r for r in rows if r.method == m]
        x = [r.lesion + 0.006 * (k - len(methods) / 2) for r in mine]  # a small offset keeps bars apart
        _errorbars(ax, x, [r.recovered for r in mine], color=colour[m], label=m)
    bound = [(p, tables.oracle_recovery(study, p)) for p in study.lesions()]
    bound = [(p, b) for p, b in bound if b is not None and b.n > 0]
    if bound:
        _oracle_bound(ax, [p for p, _ in bound], [b.mean for _, b in bound])
    ax.axhline(1.0, color="black", ls="--", lw=1)
    ax.axhline(RECOVERY_TARGET, color="gray", ls=":", lw=1)
    ax.set_xlabel("lesioned fraction p")
    ax.set_ylabel(f"recovered fraction at episode {claim_episode(study)}")
    ax.set_title("of the healthy deficit: (R - injured) / (healthy - injured)" + _clip(ax), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    if with_oracle:
        ax = axes[0][1]
        for m in methods:
            mine = [r for r in rows if r.method == m and r.of_oracle is not None and r.of_oracle.n > 0]
            _errorbars(ax, [r.lesion for r in mine], [r.of_oracle for r in mine], color=colour[m], label=m)
        ax.axhline(1.0, color="darkred", ls="-.", lw=1)
        ax.set_xlabel("lesioned fraction p")
        ax.set_ylabel("recovered fraction of the oracle bound")
        ax.set_title("of what the electrodes allow: (R - injured) / (oracle - injured)" + _clip(ax), fontsize=9)
        ax.grid(alpha=0.3)
    fig.suptitle(
        _wrap(f"{study.title}: recovery against lesion (mean, 95% interval over seeds)", 100 if with_oracle else 60),
        fontsize=11,
    )
    return _save(fig, path, provenance)


PARAMETER_NAMES = {"gravity_scale": "gravity scale", "obs_scale": "observation scale"}


def _oracle_bound(ax, x, y, **kwargs):
    """The oracle's line, drawn alike in every figure that has one."""
    ax.plot(x, y, color="darkred", ls="-.", marker="s", ms=4, label="oracle bound", **kwargs)


def _errorbars(ax, x, intervals, **kwargs):
    ax.errorbar(
        x,
        [i.mean for i in intervals],
        yerr=[[i.mean - i.low for i in intervals], [i.high - i.mean for i in intervals]],
        marker="o",
        ms=4,
        capsize=3,
        **kwargs,
    )


def robustness(group: RobustnessGroup, parameter: str, path: Path, provenance: str) -> Path:
    """Evaluation return and recovered fraction at the last online episode against the scale of one
    perturbed parameter, one row per lesion: each method's mean and 95% interval over seeds, and
    that world's healthy, injured and (where it ran) oracle lines."""
    points = tables.robustness(group, parameter)
    lesions = sorted({p.lesion for p in points})
    methods = ordered_methods({p.method for p in points})
    colour = colours(methods)
    e = tables.robustness_episode(group)
    fig, axes = plt.subplots(len(lesions), 2, figsize=(11, 3.4 * len(lesions) + 0.6), squeeze=False)
    for row, lesion in zip(axes, lesions):
        mine = [p for p in points if p.lesion == lesion]
        worlds = sorted({p.scale: p for p in mine}.values(), key=lambda p: p.scale)  # one per level for the lines
        xs = [p.scale for p in worlds]
        ax = row[0]
        for k, m in enumerate(methods):
            pm = [p for p in mine if p.method == m]
            if pm:
                offset = 0.004 * (k - len(methods) / 2)  # keeps the error bars of the methods apart
                _errorbars(
                    ax,
                    [p.scale + offset for p in pm],
                    [p.final for p in pm],
                    color=colour[m],
                    label=f"{m} (n={pm[0].final.n})",
                )
        ax.plot(xs, [p.lines.healthy for p in worlds], color="black", ls="--", lw=1, label="healthy")
        ax.plot(xs, [p.lines.injured for p in worlds], color="gray", ls=":", lw=1.2, label="injured, no stimulation")
        bound = [p for p in worlds if p.lines.oracle is not None]
        if bound:
            _oracle_bound(ax, [p.scale for p in bound], [p.lines.oracle for p in bound], lw=1)
        ax.set_ylabel(f"evaluation return at episode {e}")
        ax.set_title(f"lesion {lesion:g}: evaluation return", fontsize=9)
        ax = row[1]
        for k, m in enumerate(methods):
            pm = [p for p in mine if p.method == m and p.recovered.n > 0]
            if pm:
                _errorbars(
                    ax,
                    [p.scale + 0.004 * (k - len(methods) / 2) for p in pm],
                    [p.recovered for p in pm],
                    color=colour[m],
                    label=m,
                )
        bound = [p for p in worlds if p.oracle_recovered is not None and p.oracle_recovered.n > 0]
        if bound:
            _oracle_bound(ax, [p.scale for p in bound], [p.oracle_recovered.mean for p in bound], lw=1)
        ax.axhline(1.0, color="black", ls="--", lw=1)
        ax.set_ylabel(f"recovered fraction at episode {e}")
        ax.set_title(f"lesion {lesion:g}: of that world's healthy deficit" + _clip(ax), fontsize=9)
        for ax in row:
            ax.axvline(1.0, color="lightgray", lw=0.8)
            ax.set_xlabel(PARAMETER_NAMES.get(parameter, parameter) + " (1: the world the critic was trained in)")
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="best")
    fig.suptitle(
        _wrap(
            f"{group.title}: robustness to the {PARAMETER_NAMES.get(parameter, parameter)} of the online "
            "world (mean, 95% interval over seeds; healthy and injured lines measured in each world)",
            100,
        ),
        fontsize=11,
    )
    return _save(fig, path, provenance)


def seed_study(study: Study, groups: list[SeedGroup], path: Path, provenance: str) -> Path:
    """The f-hat seed study: evaluation return per episode, one line per learner seed, one panel per
    method, lesion and brain (injury and stimulation seeds)."""
    fig, axes = _panels(len(groups))
    for ax, g in zip(axes, groups):
        for r in g.runs:
            ax.plot(
                range(len(r.summary["eval_returns"])),
                r.summary["eval_returns"],
                lw=1.2,
                label=f"learner seed {r.summary['learner_seed']}",
            )
        patients = tables.injuries(g.runs)
        ax.axhline(sum(r.healthy for r in patients) / len(patients), color="black", ls="--", lw=1, label="healthy")
        ax.axhline(
            sum(r.injured for r in patients) / len(patients),
            color="gray",
            ls=":",
            lw=1.2,
            label="injured, no stimulation",
        )
        oracles = [r.oracle_return for r in patients]
        if oracles and all(o is not None for o in oracles):
            ax.axhline(sum(oracles) / len(oracles), color="darkred", ls="-.", lw=1, label="oracle bound")
        episodes = (
            "the same evaluation episodes"
            if g.same_episodes()
            else "--seed = learner seed: evaluation episodes and training start states differ too"
        )
        ax.set_title(
            _wrap(
                f"{g.method}, lesion {g.lesion:g}, injury seed {g.injury_seed}, stim seed {g.stim_seed} "
                f"({episodes})",
                55,
            ),
            fontsize=8,
        )
        ax.set_xlabel("online episode")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel("evaluation return")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="best")
    fig.suptitle(
        _wrap(
            f"{study.title}: f-hat seed study, one brain, evaluation return per episode per learner seed "
            "(reference lines: means over the runs' evaluation episodes)",
            50 * min(len(groups), 3),
        ),
        fontsize=11,
    )
    return _save(fig, path, provenance)
