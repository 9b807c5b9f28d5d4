"""The Ceres options of the runner: --search lbfgs and --fitter lm end to end (tiny budget), and
names that do not exist."""

import csv

import pytest
import yaml

from copac_cpp import _core
from copac_cpp.experiments import run


def test_runner_with_lbfgs_search_and_lm_fitter(tmp_path):
    out = tmp_path / "run"
    args = run.parse_args(
        [
            *"--task Pendulum-v1 --method copac-no-qupdate --search lbfgs --fitter lm".split(),
            *"--episodes 1 --eval-episodes 1 --out".split(),
            str(out),
        ]
    )
    summary = run.run(args)
    assert summary["fitter"] == "lm" and summary["search"] == "lbfgs"
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["settings"]["model"]["fitter"] == "lm" and config["settings"]["search"] == "lbfgs"
    rows = list(csv.DictReader(open(out / "progress.csv")))
    # non-convergence is counted where it can be seen, never hidden
    assert {"model_fits_not_converged", "search_not_converged"} <= set(rows[-1])
    assert int(rows[-1]["model_fits_not_converged"]) >= 0 and int(rows[-1]["search_not_converged"]) >= 0
    # the fits' wall time: nothing before the first episode, then growing with every fit
    assert float(rows[0]["model_fit_s"]) == 0.0 and float(rows[-1]["model_fit_s"]) > 0.0


@pytest.mark.parametrize("flag, value", [("--search", "annealing"), ("--fitter", "sgd")])
def test_runner_lists_the_searches_and_fitters_that_exist(tmp_path, capsys, flag, value):
    with pytest.raises(SystemExit):
        run.parse_args(["--task", "Pendulum-v1", flag, value, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    names = ("gradient", "grid", "cem", "lbfgs") if flag == "--search" else ("adam", "lm")
    assert value in err and all(f"'{n}'" in err for n in names)


def test_settings_name_the_fitters_and_reject_lm_without_copac(tmp_path):
    settings = _core.CopacSettings("copac", "lbfgs")
    assert settings.fitter == "adam" and settings.search == "lbfgs"
    settings.fitter = "lm"
    assert settings.as_dict()["model"]["fitter"] == "lm"
    with pytest.raises(ValueError, match="'adam', 'lm'"):
        settings.fitter = "sgd"
    with pytest.raises(ValueError, match="CopacSettings.search should be a registered stimulation search .*lbfgs"):
        _core.CopacSettings("copac", "annealing")
    with pytest.raises(ValueError, match="got 'annealing'"):
        settings.search = "annealing"
    assert settings.search == "lbfgs"  # a refused name leaves the settings as they were
    assert _core.stim_search_names()[:4] == ["grid", "gradient", "cem", "lbfgs"]
    with pytest.raises(ValueError, match="--fitter lm"):
        run.run(run.parse_args(["--task", "Pendulum-v1", "--method", "sac", "--fitter", "lm", "--out", str(tmp_path)]))
