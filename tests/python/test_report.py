"""The report from a tiny sweep: its numbers are the runs', it opens offline in headless Chromium with
every figure loaded, and it names the commit and the commands."""

import json
import re
import shutil
import statistics
import subprocess
import tempfile

import pytest
from conftest import STAND_IN_ORACLE_RETURN, install_stand_in_oracle

from copac_cpp.experiments import report, sweep

GRID = dict(
    tasks=["Pendulum-v1"],
    methods=["copac-no-qupdate", "copac-random"],
    lesions=[0.5, 1.0],
    seeds=[0, 1],
    episodes=2,
    eval_episodes=2,
    oracle=True,
)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    with pytest.MonkeyPatch.context() as mp:
        install_stand_in_oracle(mp)
        assert sweep.run_sweep(dict(GRID, out=str(root / "sweep")), quiet=True)["ran"] == 8 + 4
    index = report.build_report(root / "sweep", root / "report")
    return root, index


def chromium_image_check(index) -> str:
    """#image-check as headless Chromium leaves it after loading the page from disk."""
    with tempfile.TemporaryDirectory() as profile:
        dom = subprocess.run(
            [
                *"chromium --headless --no-sandbox --disable-gpu --disable-background-networking".split(),
                *"--disable-component-update --disable-sync --no-first-run".split(),
                f"--user-data-dir={profile}",
                "--dump-dom",
                index.resolve().as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=120,
            check=True,
        ).stdout
    match = re.search(r'<p id="image-check" data-status="(\w+)">([^<]*)</p>', dom)
    assert match, "the page's image check did not run"
    return match.group(1) + ": " + match.group(2)


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed (scripts/test.sh installs it)")
def test_every_figure_loads_in_headless_chromium(built, tmp_path):
    root, index = built
    images = re.findall(r'<img src="([^"]+)"', index.read_text())
    assert len(images) == 4 and all((index.parent / name).stat().st_size > 10_000 for name in images)
    assert "http://" not in index.read_text() and "https://" not in index.read_text()  # offline
    assert chromium_image_check(index) == f"ok: images: {len(images)} of {len(images)} loaded"

    broken = tmp_path / "broken"
    shutil.copytree(index.parent, broken)
    (broken / images[1]).unlink()
    assert chromium_image_check(broken / "index.html").startswith(f"broken: images: {len(images) - 1} of")


def test_the_reports_numbers_are_the_runs(built):
    root, index = built
    md = (index.parent / "report.md").read_text()
    finals = {m: [] for m in GRID["methods"]}
    for path in (root / "sweep").glob("runs/**/summary.json"):
        s = json.loads(path.read_text())
        finals[s["method"]].append(s["eval_returns"][-1])
    for method, values in finals.items():
        assert f"| {method} | 4 | {statistics.mean(values):.1f} [" in md
    # the oracle line and the recovery relative to it
    assert "| 0.5 | 2 | " in md and f"| {STAND_IN_ORACLE_RETURN:.1f} |" in md
    assert "of the oracle bound" in md and "recovered fraction at episode 2" in md
    # the claims table: every claim, each with a verdict; MBPO and SAC are not in this sweep
    claims = [line for line in md.splitlines() if re.search(r"\| (holds|fails|undecided) \|$", line)]
    assert len(claims) == 10
    assert all(line.endswith("| undecided |") for line in claims if "MBPO" in line.split("|")[1])


def test_the_report_names_its_commit_and_commands(built):
    root, index = built
    md = (index.parent / "report.md").read_text()
    assert f"python -m copac_cpp.experiments.report {root / 'sweep'} --out {root / 'report'}" in md
    assert "python -m copac_cpp.experiments.sweep --tasks Pendulum-v1" in md
    commit = report.provenance.code_version()
    assert f"at commit {commit}" in md and md.count(f"copac {commit} · ") >= 4  # every table's caption


def test_report_refuses_a_directory_without_runs(tmp_path):
    with pytest.raises(ValueError, match="no finished runs"):
        report.build_report(tmp_path, tmp_path / "out")


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """A robustness sweep (three gravity levels) and an f-hat seed study (one brain, three learner seeds)."""
    root = tmp_path_factory.mktemp("studies")
    tiny = dict(
        tasks=["Pendulum-v1"],
        methods=["copac-random"],
        lesions=[0.5],
        episodes=2,
        eval_episodes=1,
        out=str(root / "sweep"),
    )
    with pytest.MonkeyPatch.context() as mp:
        install_stand_in_oracle(mp)
        assert (
            sweep.run_sweep(
                dict(tiny, seeds=[0, 1], oracle=True, perturb_levels=["gravity=0.6", "none", "gravity=1.4"]), quiet=True
            )["ran"]
            == 12
        )
    assert sweep.run_sweep(dict(tiny, seeds=[0, 1, 2], injury_seed=0, stim_seed=0), quiet=True)["ran"] == 3
    index = report.build_report(root / "sweep", root / "report")
    return root, index


def test_the_report_draws_robustness_curves_and_the_seed_study(studies):
    root, index = studies
    html, md = index.read_text(), (index.parent / "report.md").read_text()
    images = re.findall(r'<img src="([^"]+)"', html)
    robustness = [i for i in images if i.startswith("robustness-gravity_scale-Pendulum-v1")]
    seeds = [i for i in images if i.startswith("seeds-Pendulum-v1-")]
    assert len(robustness) == 1 and len(seeds) == 1
    assert all((index.parent / name).stat().st_size > 10_000 for name in robustness + seeds)
    # the robustness table's numbers are the runs' at the last episode, per world
    finals = {}
    for path in (root / "sweep").glob("runs/**/summary.json"):
        s = json.loads(path.read_text())
        if "--injury-seed" not in json.loads((path.parent / "request.json").read_text())["argv"]:  # not the seed study
            finals.setdefault(s["perturbation"].get("gravity_scale", 1.0), []).append(s["eval_returns"][-1])
    assert sorted(finals) == [0.6, 1.0, 1.4] and all(len(v) == 2 for v in finals.values())
    for scale, values in finals.items():
        assert f"| copac-random | 0.5 | {scale:g} | 2 | {statistics.mean(values):.1f} [" in md
    assert f"| {STAND_IN_ORACLE_RETURN:.1f} |" in md  # each world's oracle line
    # the seed study: one brain, learner seeds 0-2, and the caption says the eval episodes moved with --seed
    assert "| copac-random | 0.5 | 0 | 0 | 0, 1, 2 |" in md
    assert "also sets the training episodes' start states and the evaluation episodes" in md
    commit = report.provenance.code_version()
    assert md.count(f"copac {commit} · ") >= 6
    if shutil.which("chromium"):
        assert chromium_image_check(index) == f"ok: images: {len(images)} of {len(images)} loaded"


def test_a_sweep_with_one_world_and_no_pinned_brain_has_neither_figure(built):
    _, index = built
    assert "robustness-" not in index.read_text() and "seeds-" not in index.read_text()
