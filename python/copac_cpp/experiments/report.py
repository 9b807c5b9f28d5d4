"""The study's report from a sweep directory: figures, tables and the paper's claims.

    python -m copac_cpp.experiments.report DIR --out REPORT

Writes REPORT/index.html (opens offline; the PNG figures sit beside it) and REPORT/report.md with,
for each task: the healthy, injured and oracle lines; evaluation and training return per episode
(mean and 95% interval over seeds, one panel per lesion); a bar chart at episode 25 (or the last)
with Welch's t and Mann-Whitney U brackets, Holm-corrected; recovered fraction against lesion,
of the healthy deficit and of the oracle bound's; episodes to 80% recovery; the f-hat seed study
(evaluation return per episode, one line per learner seed) where runs share a brain but not the
learner; robustness curves (return and recovered fraction at the last episode against the
perturbation's scale) where the sweep has more than one perturbation level; and, for the whole
sweep, a table of the paper's claims with statistic, n and verdict. Every figure and table names
the commit and the command that made it, and the report names the sweep commands behind the runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
from collections import Counter
from pathlib import Path

from copac_cpp.experiments import provenance
from copac_cpp.experiments import report_figures as figures
from copac_cpp.experiments import report_tables as tables
from copac_cpp.experiments.report_claims import check_claims
from copac_cpp.experiments.report_data import (
    RobustnessGroup,
    Study,
    claim_episode,
    load_sweep,
    robustness_groups,
    seed_groups,
    sweep_invocations,
)
from copac_cpp.experiments.report_page import markdown, page
from copac_cpp.experiments.report_stats import RECOVERY_TARGET, mean_ci

MODULE = "copac_cpp.experiments.report"


def interval(ci, digits: int) -> str:
    if ci is None or ci.n == 0:
        return "n/a"
    if ci.n == 1:
        return f"{ci.mean:.{digits}f} (n=1)"
    return f"{ci.mean:.{digits}f} [{ci.low:.{digits}f}, {ci.high:.{digits}f}]"


def number(x, digits: int = 1) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


def p_value(p: float) -> str:
    return "n/a" if p != p else f"{p:.3g}"


def episodes_text(values: list, budget: int) -> str:
    if not values:
        return "n/a (no deficit)"
    reached = sorted(v for v in values if v is not None)
    ranked = sorted(budget + 1 if v is None else v for v in values)
    median = statistics.median(ranked)
    shown = f"> {budget}" if median > budget else f"{median:g}"
    return f"{shown} (reached {len(reached)}/{len(values)})"


def study_blocks(study: Study, out: Path, stamp: str) -> list[tuple]:
    e = claim_episode(study)
    slug = study.slug
    methods = study.methods()
    n_runs = sum(len(study.all_runs(m)) for m in methods)
    eval_episodes = study.all_runs(methods[0])[0].summary["eval_episodes"]
    blocks = [
        ("h2", study.title),
        (
            "p",
            f"{n_runs} runs: methods {', '.join(methods)}; lesions {', '.join(f'{p:g}' for p in study.lesions())}; "
            f"{study.episodes()} online episodes, each evaluated over {eval_episodes} episodes.",
        ),
    ]
    rows = []
    for lesion in study.lesions():
        ln = tables.lines(study, lesion)
        bound = tables.oracle_recovery(study, lesion)
        rows.append(
            [
                f"{lesion:g}",
                ln.n,
                number(ln.healthy),
                number(ln.injured),
                number(ln.oracle),
                interval(bound, 2) if bound else "n/a",
            ]
        )
    blocks.append(
        (
            "table",
            [
                "lesion",
                "injuries",
                "healthy",
                "injured (no stimulation)",
                "oracle bound",
                "oracle's recovered fraction",
            ],
            rows,
            f"means over injuries · {stamp}",
        )
    )
    for key, name in (("eval_returns", "evaluation"), ("train_returns", "training")):
        path = figures.per_episode(study, key, out / f"{name}-{slug}.png", stamp)
        blocks.append(("img", path.name, f"{study.title}: {name} return per episode"))
    path = figures.bars(study, out / f"bars-{slug}.png", stamp)
    blocks.append(("img", path.name, f"{study.title}: evaluation return at episode {e}"))
    final = tables.final_by_method(study)
    comps = {c.other: c for c in tables.comparisons(study)}
    rows = []
    for m in methods:
        c = comps.get(m)
        rows.append(
            [
                m,
                len(final[m]),
                interval(mean_ci(final[m]), 1),
                p_value(c.welch) if c else "reference",
                p_value(c.welch_holm) if c else "",
                p_value(c.mann_whitney) if c else "",
                p_value(c.mann_whitney_holm) if c else "",
            ]
        )
    blocks.append(
        (
            "table",
            [
                "method",
                "n",
                f"evaluation at episode {e} [95% CI]",
                f"Welch p vs {methods[0]}",
                "Holm",
                "Mann-Whitney p",
                "Holm",
            ],
            rows,
            f"every lesion pooled; two-sided tests; Holm over the {len(methods) - 1} comparisons · {stamp}",
        )
    )
    path = figures.recovery(study, out / f"recovery-{slug}.png", stamp)
    blocks.append(("img", path.name, f"{study.title}: recovered fraction against lesion"))
    rows = [
        [
            r.method,
            f"{r.lesion:g}",
            r.recovered.n,
            interval(r.recovered, 2),
            interval(r.of_oracle, 2),
            episodes_text(r.to_80, e),
        ]
        for r in tables.recovery(study)
    ]
    blocks.append(
        (
            "table",
            [
                "method",
                "lesion",
                "n",
                f"recovered fraction at episode {e}",
                "of the oracle bound",
                f"episodes to {RECOVERY_TARGET:.0%} recovery (median)",
            ],
            rows,
            f"a run that never reached {RECOVERY_TARGET:.0%} counts as beyond {e} episodes · {stamp}",
        )
    )
    return blocks + seed_study_blocks(study, out, stamp)


def seed_study_blocks(study: Study, out: Path, stamp: str) -> list[tuple]:
    """The f-hat seed study: runs on one brain (injury and stimulation seeds) with several learner seeds."""
    groups = seed_groups(study)
    if not groups:
        return []
    path = figures.seed_study(study, groups, out / f"seeds-{study.slug}.png", stamp)
    same = all(g.same_episodes() for g in groups)
    episodes = (
        "Every run of a brain had the same --seed, so the same training start states and evaluation "
        "episodes: only the learner differs."
        if same
        else "The learner seed was varied through --seed (the sweep's --seeds), which also sets the training "
        "episodes' start states and the evaluation episodes (seeds 1000000 + 1000 seed onwards): the "
        "lines differ in those as well as in the learner (f-hat's initialisation, the search, the agent)."
    )
    e = study.episodes()
    rows = []
    for g in groups:
        final = [r.summary["eval_returns"][e] for r in g.runs]
        rows.append(
            [
                g.method,
                f"{g.lesion:g}",
                g.injury_seed,
                g.stim_seed,
                ", ".join(str(r.summary["learner_seed"]) for r in g.runs),
                interval(mean_ci(final), 1),
                f"{min(final):.1f} to {max(final):.1f}",
            ]
        )
    return [
        ("h3", f"{study.title}: the f-hat seed study"),
        ("p", f"One brain, several learner seeds. {episodes}"),
        ("img", path.name, f"{study.title}: evaluation return per episode, one line per learner seed"),
        (
            "table",
            [
                "method",
                "lesion",
                "injury seed",
                "stim seed",
                "learner seeds",
                f"evaluation at episode {e} [95% CI over learner seeds]",
                "range",
            ],
            rows,
            stamp,
        ),
    ]


def robustness_blocks(group: RobustnessGroup, out: Path, stamp: str) -> list[tuple]:
    """Robustness curves of one task over its perturbation levels, one figure per perturbed parameter."""
    e = tables.robustness_episode(group)
    levels = ", ".join(
        " ".join(f"{k} {v:g}" for k, v in sorted(level.items())) or "nominal" for level, _ in group.levels
    )
    blocks = [
        ("h2", f"Robustness: {group.title}"),
        (
            "p",
            f"The online world perturbed (the critic and the brain were trained in the nominal one); levels: "
            f"{levels}. Evaluation return and recovered fraction at episode {e}; each world's healthy and "
            "injured lines are measured in that world.",
        ),
    ]
    for parameter in group.scales():
        path = figures.robustness(group, parameter, out / f"robustness-{parameter}-{group.slug}.png", stamp)
        blocks.append(("img", path.name, f"{group.title}: robustness to {parameter}"))
        rows = [
            [
                p.method,
                f"{p.lesion:g}",
                f"{p.scale:g}",
                p.final.n,
                interval(p.final, 1),
                interval(p.recovered, 2),
                number(p.lines.healthy),
                number(p.lines.injured),
                number(p.lines.oracle),
            ]
            for p in tables.robustness(group, parameter)
        ]
        blocks.append(
            (
                "table",
                [
                    "method",
                    "lesion",
                    parameter,
                    "n",
                    f"evaluation at episode {e} [95% CI]",
                    "recovered fraction [95% CI]",
                    "healthy",
                    "injured",
                    "oracle bound",
                ],
                rows,
                stamp,
            )
        )
    return blocks


def replay_blocks(sweep_dir: Path, out: Path) -> list[tuple]:
    """The replay videos (copac_cpp.experiments.video) found in the sweep's run directories,
    copied beside the page, one block each."""
    found = sorted(p for pattern in ("replay.mp4", "replay.gif") for p in (sweep_dir / "runs").rglob(pattern))
    if not found:
        return []
    blocks = [
        ("h2", "Replays"),
        (
            "p",
            "One evaluation episode under the healthy brain, the injured brain and the injured brain with the "
            "run's learned stimulation (`python -m copac_cpp.experiments.video RUN_DIR`).",
        ),
    ]
    (out / "videos").mkdir(exist_ok=True)
    for path in found:
        run = path.parent.relative_to(sweep_dir / "runs")
        target = out / "videos" / ("_".join(run.parts) + path.suffix)
        shutil.copyfile(path, target)
        caption = str(run)
        info = path.parent / "replay.json"
        if info.exists():
            r = json.loads(info.read_text())
            returns = r.get("returns", {})
            caption += (
                f": episode seed {r.get('episode_seed')}, returns healthy {returns.get('healthy', float('nan')):.1f}, "
                f"injured {returns.get('injured', float('nan')):.1f}, "
                f"stimulated {returns.get('stimulated', float('nan')):.1f}"
            )
            if r.get("rerun_matches_summary") is False:
                caption += " (the re-run differed from the run's summary)"
        blocks.append(("video", f"videos/{target.name}", caption))
    return blocks


def build_report(sweep_dir: str | Path, out: str | Path, command: str | None = None) -> Path:
    """Writes the report of `sweep_dir` into `out`; returns the path of index.html."""
    sweep_dir, out = Path(sweep_dir), Path(out)
    studies = load_sweep(sweep_dir)
    if not studies:
        raise ValueError(f"no finished runs under {sweep_dir / 'runs'} (is it a sweep directory?)")
    out.mkdir(parents=True, exist_ok=True)
    commit = provenance.code_version()
    command = command or provenance.command(MODULE, [str(sweep_dir), "--out", str(out)])
    stamp = f"copac {commit} · {command}"
    run_commits = Counter(r.commit or "unknown" for s in studies for m in s.methods() for r in s.all_runs(m))
    sweeps = []
    for inv in sweep_invocations(sweep_dir):
        if (inv["command"], inv["commit"]) not in sweeps:
            sweeps.append((inv["command"], inv["commit"]))
    blocks = [
        ("h1", f"CopAC study: {sweep_dir}"),
        (
            "p",
            f"This page: `{command}` at commit {commit}. Its runs were made at commit "
            + ", ".join(f"{c} ({n} runs)" for c, n in run_commits.most_common())
            + " by:",
        ),
        ("code", "\n".join(f"{cmd}    # commit {c}" for cmd, c in sweeps) or "(no sweep.json)"),
        ("h2", "The paper's claims"),
    ]
    rows = [[c.claim, c.criterion, c.statistic, c.n, c.verdict] for c in check_claims(studies)]
    blocks.append(
        (
            "table",
            ["claim", "criterion", "statistic", "n", "verdict"],
            rows,
            f"undecided: a method or task the claim needs is not in the sweep · {stamp}",
        )
    )
    for study in studies:
        blocks += study_blocks(study, out, stamp)
    for group in robustness_groups(studies):
        blocks += robustness_blocks(group, out, stamp)
    blocks += replay_blocks(sweep_dir, out)
    (out / "report.md").write_text(markdown(blocks))
    index = out / "index.html"
    index.write_text(page(f"CopAC study: {sweep_dir.name}", blocks))
    return index


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_dir", help="a sweep's directory (python -m copac_cpp.experiments.sweep --out DIR)")
    parser.add_argument("--out", required=True, help="the report's directory")
    args = parser.parse_args(argv)
    index = build_report(args.sweep_dir, args.out, provenance.command(MODULE, argv))
    print(f"report: {index} and {index.parent / 'report.md'}")


if __name__ == "__main__":
    main()
