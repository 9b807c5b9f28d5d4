"""The MBPO coprocessor baseline (docs/spec.md §9) in the runner: small sizes, the schedule of docs/spec.md §9."""

import csv
import json

import pytest

import copac_cpp
from copac_cpp import _core
from copac_cpp.experiments import run

SMALL = [
    *"--mbpo-rollouts-per-step 20 --mbpo-updates-per-step 2 --mbpo-sac-hidden 32 32".split(),
    *"--mbpo-model-hidden 32 32 --mbpo-train-period 100".split(),
]


def mbpo_args(tmp_path, name, *extra):
    return run.parse_args(
        [
            *"--task Pendulum-v1 --method mbpo --episodes 2 --eval-episodes 2 --out".split(),
            str(tmp_path / name),
            *SMALL,
            *extra,
        ]
    )


def test_defaults_are_the_specs():
    s = copac_cpp.MbpoSettings().as_dict()
    assert (s["members"], s["elites"], s["model_hidden"], s["patience"]) == (7, 5, [200] * 4, 5)
    assert (s["model_lr"], s["weight_decay"], s["model_batch_size"], s["holdout_ratio"]) == (1e-3, 1e-5, 256, 0.2)
    assert (s["model_train_period"], s["rollouts_per_step"], s["updates_per_step"]) == (250, 400, 40)
    assert (s["sac_hidden"], s["alpha"], s["target_update_interval"]) == ([512, 512], 0.2, 4)
    assert s["horizon"] == [1, 15] and s["horizon_epochs"] == [20, 150]
    settings = copac_cpp.MbpoSettings()
    assert [settings.horizon_at(e) for e in (1, 20, 25, 85, 150, 400)] == [1, 1, 1, 8, 15, 15]


def test_runner_mbpo_is_deterministic_on_one_or_two_threads_and_logs_its_counters(tmp_path):
    a = run.run(mbpo_args(tmp_path, "a", "--seed", "1"))
    b = run.run(mbpo_args(tmp_path, "b", "--seed", "1", "--threads", "2"))
    on_disk = [json.loads((tmp_path / d / "summary.json").read_text()) for d in ("a", "b")]
    for s in (a, b, *on_disk):
        assert s.pop("wall_s") > 0
    assert a == b and on_disk[0] == on_disk[1]
    assert a["method"] == "mbpo" and len(a["eval_returns"]) == 3
    rows = list(csv.DictReader(open(tmp_path / "a" / "progress.csv")))
    assert [int(r["dropped_nonfinite"]) for r in rows] == [0, 0, 0]
    # rollouts from the first fit (step 100) on: 301 steps x 20 rollouts of horizon 1 (Pendulum never ends)
    assert int(rows[-1]["model_steps"]) == 301 * 20
    config = (tmp_path / "a" / "config.yaml").read_text()
    assert "rollouts_per_step: 20" in config and "model_buffer_size: 20000" in config  # 5 x 200 x 20 x 1


def test_runner_mbpo_on_lunarlander_stepped_from_python(tmp_path):
    # LunarLander's episodes run in Python; MBPO learns from each step and rolls its model out with
    # the lander's own termination rule (off screen), deterministically under a seed
    def lunar(name):
        return run.parse_args(
            [*"--task LunarLander-v2 --method mbpo --episodes 2 --eval-episodes 1 --out".split(), str(tmp_path / name)]
            + SMALL
        )

    a, b = run.run(lunar("a")), run.run(lunar("b"))
    assert a.pop("wall_s") > 0 and b.pop("wall_s") > 0 and a == b
    assert len(a["eval_returns"]) == 3 and a["env_steps"] > 100 and a["envelope_events"] == 0
    rows = list(csv.DictReader(open(tmp_path / "a" / "progress.csv")))
    assert int(rows[-1]["model_steps"]) > 0 and int(rows[-1]["dropped_nonfinite"]) == 0


def test_mbpo_rejects_bad_settings_and_an_unknown_task():
    with pytest.raises(ValueError, match="elites"):
        copac_cpp.MbpoSettings(elites=9)
    with pytest.raises(ValueError, match="no termination rule"):
        copac_cpp.MbpoStimulationPolicy(
            "NoSuchTask-v0", 3, 2, _core.EnvelopeSettings(), copac_cpp.MbpoSettings(model_hidden=[4], sac_hidden=[4])
        )
