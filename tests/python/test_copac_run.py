"""The CopAC runner and demo end to end (small budgets), the searches from Python, and bad input."""

import csv
import json
import shutil
from dataclasses import replace

import numpy as np
import pytest
import yaml

import copac_cpp
from copac_cpp import brains, task_table
from copac_cpp.experiments import demo, run
from copac_cpp.tasks import make_task


def run_args(tmp_path, *extra):
    return run.parse_args(
        ["--task", "Pendulum-v1", "--episodes", "3", "--eval-episodes", "2", "--out", str(tmp_path / "run"), *extra]
    )


@pytest.mark.parametrize("method", run.METHODS)
def test_runner_writes_config_progress_and_summary(tmp_path, method):
    # MBPO at the sizes of docs/spec.md costs seconds per patient step; the runner's plumbing is the same small
    small = ["--mbpo-updates-per-step", "2", "--mbpo-rollouts-per-step", "20", "--mbpo-sac-hidden", "32", "32"]
    summary = run.run(run_args(tmp_path, "--method", method, *(small if method == "mbpo" else [])))
    out = tmp_path / "run"
    assert (out / "config.yaml").exists()
    rows = list(csv.DictReader(open(out / "progress.csv")))
    assert [int(r["episode"]) for r in rows] == [0, 1, 2, 3]
    assert int(rows[-1]["env_steps"]) == 600  # three 200-step Pendulum episodes
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(summary))
    assert len(summary["eval_returns"]) == 4 and len(summary["train_returns"]) == 3
    assert summary["healthy_return"] > summary["injured_return"] + 300  # lesion 0.5 hurts
    assert summary["wall_s"] > 0 and summary["envelope_events"] == 0
    if method in ("copac", "copac-no-qupdate"):  # the argmax collects near-healthy returns from episode 2 on
        assert summary["train_returns"][-1] > summary["injured_return"]
    if method.startswith("copac"):  # the fitted f-hat, for the deployable controller (cpp/controller)
        f_hat = copac_cpp.Mlp.load(str(out / "f_hat.mlp"))
        assert f_hat.sizes == [3 + 2, 64, 32, 8, 1]


def test_runner_is_deterministic_under_a_seed(tmp_path):
    a = run.run(run_args(tmp_path / "a", "--method", "copac-no-qupdate", "--seed", "1"))
    b = run.run(run_args(tmp_path / "b", "--method", "copac-no-qupdate", "--seed", "1"))
    assert a["eval_returns"] == b["eval_returns"] and a["train_returns"] == b["train_returns"]


def test_runner_on_a_mujoco_task(tmp_path):
    args = run.parse_args(
        [
            *"--task Reacher-v4 --method copac-no-qupdate --episodes 2 --eval-episodes 2 --out".split(),
            str(tmp_path / "reacher"),
        ]
    )
    summary = run.run(args)
    assert summary["env_steps"] == 100 and len(summary["eval_returns"]) == 3


def test_runner_rejects_bad_input(tmp_path):
    with pytest.raises(ValueError, match="units of hidden layer 2"):
        run.run(run_args(tmp_path, "--stim-dim", "40"))  # the MLP brain has 32 units to stimulate
    with pytest.raises(ValueError, match=r"lesion should be in \[0, 1\]"):
        run.run(run_args(tmp_path, "--lesion", "1.5"))
    with pytest.raises(ValueError, match="infeasible"):
        run.run(run_args(tmp_path, "--search", "grid", "--stim-dim", "16"))
    with pytest.raises(ValueError, match="unknown task"):
        run.run(run.parse_args(["--task", "Hopper-v4", "--out", str(tmp_path / "x")]))


def test_runner_names_a_missing_or_mismatched_critic(tmp_path, monkeypatch):
    models = tmp_path / "models"
    monkeypatch.setattr(brains, "MODELS", models)
    monkeypatch.setattr(brains, "TRAINED", tmp_path / "trained")
    with pytest.raises(FileNotFoundError, match="train_world_sac"):
        run.run(run_args(tmp_path))
    # Reacher's critics where Pendulum's belong: the agent refuses them
    shutil.copytree(
        brains.Path(copac_cpp.__file__).parent / "models" / "world" / "Reacher-v4", models / "world" / "Pendulum-v1"
    )
    shutil.copy(
        brains.Path(copac_cpp.__file__).parent / "models" / "world" / "Pendulum-v1" / "actor.mlp",
        models / "world" / "Pendulum-v1" / "actor.mlp",
    )
    with pytest.raises(ValueError, match="world critic"):
        run.run(run_args(tmp_path))


def test_demo_prints_a_table_and_saves_the_plot(tmp_path, capsys):
    demo.main(["--episodes", "2", "--out", str(tmp_path / "demo")])
    printed = capsys.readouterr().out
    assert "copac-random" in printed and "healthy" in printed
    assert (tmp_path / "demo" / "evaluation.png").stat().st_size > 10_000


def test_searches_agree_with_the_grid_from_python():
    f_hat = copac_cpp.Mlp([5, 16, 1], output="tanh", seed=1)
    q1, q2 = copac_cpp.Mlp([4, 16, 1], seed=2), copac_cpp.Mlp([4, 16, 1], seed=3)
    rng = np.random.default_rng(0)
    grid = copac_cpp.GridSearch(3, 2)
    for search in (copac_cpp.GradientSearch(3, 2), copac_cpp.CemSearch(3, 2)):
        for _ in range(20):
            obs = rng.uniform(-1, 1, 3)
            _, best = grid.argmax(obs, f_hat, q1, q2)
            stim, value = search.argmax(obs, f_hat, q1, q2)
            assert np.all(np.abs(stim) <= 5.0) and value >= best - 1e-3
    with pytest.raises(ValueError, match="obs.size should be 3"):
        grid.argmax(np.zeros(4), f_hat, q1, q2)
    with pytest.raises(ValueError, match="do not fit"):
        grid.argmax(np.zeros(3), q1, q1, q2)


@pytest.mark.parametrize("task", ["Pendulum-v1", "LunarLander-v2"])
def test_runner_feeds_fhat_the_previous_world_action(tmp_path, task):
    # Pendulum's loop runs in C++, LunarLander's in Python: both tell the agent every step's action,
    # else it refuses to decide again (see test_an_agent_reading_the_previous_action_must_be_told_it)
    out = tmp_path / "prev"
    flags = f"--task {task} --method copac-no-qupdate --episodes 2 --eval-episodes 1 --model-previous-action --out"
    summary = run.run(run.parse_args([*flags.split(), str(out)]))
    spec = make_task(task)
    f_hat = copac_cpp.Mlp.load(str(out / "f_hat.mlp"))
    assert f_hat.sizes[0] == spec.obs_dim + len(spec.act_low) + 2  # (obs, previous action, stimulation)
    assert summary["model_previous_action"] is True and all(np.isfinite(summary["eval_returns"]))
    with pytest.raises(ValueError, match="--model-previous-action is a CopAC option"):
        run.run(run_args(tmp_path, "--method", "sac", "--model-previous-action"))
    with pytest.raises(ValueError, match="--model-recorded reads the electrodes' recording: it needs --brain mrnn"):
        run.run(run_args(tmp_path, "--method", "copac-no-qupdate", "--model-recorded"))


def test_runner_feeds_fhat_the_recording_of_a_modular_rnn(tmp_path):
    out = tmp_path / "rec"
    flags = "--task myoElbowPose1D6MRandom-v0 --method copac-no-qupdate --episodes 1 --eval-episodes 1 --stim-dim 16"
    flags += " --electrodes bryan --model-previous-action --model-recorded --out"
    summary = run.run(run.parse_args([*flags.split(), str(out)]))
    f_hat = copac_cpp.Mlp.load(str(out / "f_hat.mlp"))
    assert f_hat.sizes[0] == 9 + 6 + 16 + 16  # (obs, previous action, recording, stimulation)
    assert summary["model_recorded"] is True and all(np.isfinite(summary["eval_returns"]))


def test_copac_calibrates_its_critic_on_mhat_with_a_predicted_recording(tmp_path):
    # the first calibration phase comes after the fourth episode (docs/spec.md §7); a short one here
    flags = "--task myoElbowPose1D6MRandom-v0 --method copac --episodes 4 --eval-episodes 1 --stim-dim 16"
    flags += " --electrodes bryan --model-previous-action --model-recorded"
    flags += " --calibration-episodes 1 --calibration-fit-period 50 --out"
    summary = run.run(run.parse_args([*flags.split(), str(tmp_path / "rec")]))
    with open(tmp_path / "rec" / "progress.csv") as f:
        last = list(csv.DictReader(f))[-1]
    assert summary["model_recorded"] is True and int(last["model_steps"]) > 0
    assert int(last["dropped_nonfinite"]) == 0 and all(np.isfinite(summary["eval_returns"]))


def test_an_agent_reading_the_previous_action_must_be_told_it():
    q1, q2 = brains.world_critics("Pendulum-v1")
    settings = copac_cpp.CopacSettings("copac-no-qupdate")
    settings.model_previous_action = True
    agent = copac_cpp.CopacAgent("Pendulum-v1", "", 2, q1, q2, copac_cpp.EnvelopeSettings(), settings, 0)
    obs = np.array([0.1, 0.9, -2.0])
    with pytest.raises(RuntimeError, match="call perceive"):
        agent.act(obs)  # not told of the reset
    agent.perceive()
    agent.act(obs)
    with pytest.raises(RuntimeError, match="call perceive"):
        agent.act(obs)
    agent.perceive(np.array([1.5]))
    assert agent.act(obs).shape == (2,)
    with pytest.raises(ValueError, match="reads the recording of 2 electrodes, perceived none"):
        recorded = copac_cpp.CopacSettings("copac-no-qupdate")
        recorded.model_recorded = True
        copac_cpp.CopacAgent("Pendulum-v1", "", 2, q1, q2, copac_cpp.EnvelopeSettings(), recorded, 0).perceive()


def test_runner_warns_when_the_lesion_silences_every_electrode():
    from copac_cpp.coprocessor import make_coprocessor_mdp

    # injury seed 0 silences M1 units 33 and 67, the two units the icml electrodes drive
    with pytest.warns(UserWarning, match=r"electrodes \[0, 1\] drive only silenced M1 units"):
        run.warn_if_stimulation_cannot_act(make_coprocessor_mdp("myoElbowPose1D6MRandom-v0", "mrnn", 0.5, 2, 0))


def test_runner_on_lunarlander_steps_the_agent_from_python(tmp_path):
    args = run.parse_args(
        [
            *"--task LunarLander-v2 --method copac-no-qupdate --episodes 2 --eval-episodes 1".split(),
            *"--out".split(),
            str(tmp_path / "ll"),
        ]
    )
    summary = run.run(args)
    assert len(summary["eval_returns"]) == 3 and summary["env_steps"] > 0


def test_runner_calibrates_q_on_lunarlander(tmp_path):
    # M-hat on a second Gymnasium LunarLander, stepped from C++: phases after episodes 4 and 5
    args = run.parse_args(
        [
            *"--task LunarLander-v2 --method copac --episodes 5 --eval-episodes 1".split(),
            *"--calibration-episodes 1 --out".split(),
            str(tmp_path / "ll"),
        ]
    )
    summary = run.run(args)
    rows = list(csv.DictReader(open(tmp_path / "ll" / "progress.csv")))
    model_steps = [int(r["model_steps"]) for r in rows]
    assert model_steps[:4] == [0, 0, 0, 0] and 500 < model_steps[4] < model_steps[5]  # warm-up once, then an episode
    assert len(summary["eval_returns"]) == 6 and all(np.isfinite(summary["eval_returns"]))


def test_q_calibration_can_start_after_an_earlier_episode(tmp_path):
    # the first phase after episode 1 instead of 4: its warm-up, then one M-hat episode per phase
    summary = run.run(
        run_args(tmp_path, *"--method copac --calibration-first-episode 1 --calibration-episodes 1".split())
    )
    rows = list(csv.DictReader(open(tmp_path / "run" / "progress.csv")))
    model_steps = [int(r["model_steps"]) for r in rows]
    assert model_steps[0] == 0 and 500 < model_steps[1] < model_steps[2] < model_steps[3]
    assert summary["calibration_first_episode"] == 1
    with pytest.raises(ValueError, match="first_episode.*>= 1.*0"):
        run.run(run_args(tmp_path / "zero", *"--method copac --calibration-first-episode 0".split()))


def test_results_table_summarises_run_directories(tmp_path, capsys):
    from copac_cpp.experiments import results_table

    for seed in (0, 1):
        run.run(
            run.parse_args(
                [
                    *"--task Pendulum-v1 --method copac-no-qupdate --episodes 2 --eval-episodes 1".split(),
                    *"--seed".split(),
                    str(seed),
                    "--out",
                    str(tmp_path / "Pendulum-v1" / "copac-no-qupdate" / f"seed{seed}"),
                ]
            )
        )
    results_table.main([str(tmp_path), "--episodes", "0", "1", "2"])
    printed = capsys.readouterr().out
    assert "| copac-no-qupdate | 1 |" in printed and "| **copac-no-qupdate** | mean |" in printed
    assert "recovered ep 2" in printed and "of bound" not in printed
    # a variant is its own group; an injury's oracle bound (here: healthy) adds the shares of it
    flags = "--task Pendulum-v1 --method copac-no-qupdate --episodes 2 --eval-episodes 1 --model-previous-action"
    run.run(run.parse_args([*flags.split(), "--out", str(tmp_path / "variant")]))
    for seed in (0, 1):
        s = json.loads((tmp_path / "Pendulum-v1" / "copac-no-qupdate" / f"seed{seed}" / "summary.json").read_text())
        bound = {k: s[k] for k in ("task", "lesion", "injury_seed", "stim_dim", "healthy_return", "injured_return")}
        (tmp_path / f"oracle{seed}").mkdir()
        (tmp_path / f"oracle{seed}" / "summary.json").write_text(
            json.dumps({**bound, "oracle_return": s["healthy_return"]})
        )
    results_table.main([str(tmp_path), "--episodes", "0", "1", "2"])
    printed = capsys.readouterr().out
    assert "| copac-no-qupdate +action | 0 |" in printed and "Oracle bound (recovered fraction): 1.00 / 1.00" in printed
    assert "of bound ep 1 | of bound ep 2 |" in printed


def test_results_table_keeps_electrode_placements_apart(tmp_path, capsys):
    from copac_cpp.experiments import results_table

    # two placements on one injury: the same unstimulated lines, each with its own oracle bound
    base = dict(task="myoHandReachFixed-v0", lesion=0.5, seed=0, injury_seed=0, stim_dim=16, brain="mrnn")
    base.update(healthy_return=700.0, injured_return=100.0, train_returns=[0.0], wall_s=1.0)
    for where, final, bound in (("bryan", 250.0, 400.0), ("probe", 400.0, 700.0)):
        run_dir = tmp_path / where / "run"
        run_dir.mkdir(parents=True)
        (run_dir / "config.yaml").write_text(f"electrodes: {where}\n")  # as before summaries held it
        (run_dir / "summary.json").write_text(json.dumps({**base, "method": "copac", "eval_returns": [100.0, final]}))
        oracle = {**base, "electrodes": where, "oracle_return": bound}
        (tmp_path / where / "oracle").mkdir()
        (tmp_path / where / "oracle" / "summary.json").write_text(json.dumps(oracle))
    results_table.main([str(tmp_path), "--episodes", "0", "1"])
    printed = capsys.readouterr().out
    assert "electrodes bryan, 16 channels" in printed and "electrodes probe, 16 channels" in printed
    assert (
        "Oracle bound (recovered fraction): 0.50." in printed and "Oracle bound (recovered fraction): 1.00." in printed
    )
    assert "| copac | 0 | 100.0 | 250.0 | 0.25 | 0.25 | 0.50 | 0.50 |" in printed  # bryan: half its bound


def test_results_table_pairs_variants_by_injury_seed(tmp_path, capsys):
    from copac_cpp.experiments import results_table

    # healthy 700 and injured 100: a return r recovers (r - 100) / 600 of the deficit
    base = dict(task="myoHandReachFixed-v0", lesion=0.5, stim_dim=16, brain="mrnn", method="copac")
    base.update(healthy_return=700.0, injured_return=100.0, train_returns=[0.0], wall_s=1.0)
    finals = {("bryan", 0): (250.0, 400.0), ("bryan", 1): (400.0, 430.0), ("probe", 0): (100.0, 160.0)}
    for (where, seed), (reference, earlier) in finals.items():
        for first, final in ((4, reference), (1, earlier)):
            run_dir = tmp_path / where / f"q{first}-seed{seed}"
            run_dir.mkdir(parents=True)
            summary = dict(base, electrodes=where, seed=seed, injury_seed=seed, calibration_first_episode=first)
            (run_dir / "summary.json").write_text(json.dumps({**summary, "eval_returns": [100.0, final]}))
    results_table.main([str(tmp_path), "--episodes", "0", "1", "--paired", "copac"])
    printed = capsys.readouterr().out
    assert "| copac Q from ep 1 | 1 | 100.0 | 430.0 |" in printed
    assert "- copac Q from ep 1 minus copac, ep 1: +0.15 ± 0.10 over 2 (+0.25 / +0.05)" in printed  # bryan
    assert "- copac Q from ep 1 minus copac, ep 1: +0.10 ± nan over 1 (+0.10)" in printed  # probe
    assert "- copac Q from ep 1 minus copac, ep 1: +0.13 ± 0.06 over 3\n" in printed  # pooled
    assert "- copac Q from ep 1 minus copac, ep 0: +0.00 ± 0.00 over 3\n" in printed
    # copac-offline calibrates Q too, so its schedule names its row group; copac-no-qupdate's does not
    assert results_table.label(dict(method="copac-offline", calibration_first_episode=2)) == "copac-offline Q from ep 2"
    assert results_table.label(dict(method="copac-no-qupdate", calibration_first_episode=2)) == "copac-no-qupdate"


def test_runner_trains_a_missing_world_agent_when_asked(tmp_path, monkeypatch):
    monkeypatch.setattr(brains, "MODELS", tmp_path / "models")
    monkeypatch.setattr(brains, "TRAINED", tmp_path / "trained")
    monkeypatch.setitem(
        task_table.BY_ID, "Pendulum-v1", replace(task_table.info("Pendulum-v1"), sac_budget=300)
    )  # a short budget for the test
    summary = run.run(run_args(tmp_path, "--method", "copac-no-qupdate", "--train-missing"))
    assert (tmp_path / "trained" / "world" / "Pendulum-v1" / "critic1.mlp").exists()
    assert len(summary["eval_returns"]) == 4


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--seed", "-1"], r"--seed should be in \[0, 2\^40\), got -1"),
        (["--seed", str(2**64)], "--seed should be in"),
        (["--stim-dim", "0"], r"--stim-dim \(stimulation channels\)"),
    ],
)
def test_runner_cli_names_out_of_range_seeds_and_zero_channels(tmp_path, flags, message):
    with pytest.raises(SystemExit, match=message):
        run.main(["--task", "Pendulum-v1", "--out", str(tmp_path / "x"), *flags])


def test_injury_stimulation_and_learner_seeds_vary_alone(tmp_path):
    from copac_cpp.coprocessor import make_coprocessor_mdp

    def brain(**seeds):
        state = make_coprocessor_mdp("Pendulum-v1", "mlp", 0.5, 2, 1, **seeds).brain_state()
        return np.asarray(state["lesion_mask"]), list(state["stim_units"])

    mask, units = brain()
    assert np.array_equal(brain(injury_seed=1, stim_seed=1)[0], mask)  # the defaults are --seed
    other_mask, same_units = brain(injury_seed=7)
    assert not np.array_equal(other_mask, mask) and same_units == units
    same_mask, other_units = brain(stim_seed=7)
    assert np.array_equal(same_mask, mask) and other_units != units

    base = run.run(run_args(tmp_path / "base", "--method", "copac-no-qupdate", "--seed", "1"))
    assert (base["injury_seed"], base["stim_seed"], base["learner_seed"]) == (1, 1, 1)
    learner = run.run(
        run_args(tmp_path / "learner", "--method", "copac-no-qupdate", "--seed", "1", "--learner-seed", "7")
    )
    assert learner["learner_seed"] == 7 and learner["injury_seed"] == 1
    assert learner["injured_return"] == base["injured_return"]  # the same patient, the same episodes
    assert learner["eval_returns"] != base["eval_returns"]  # another f-hat
    injury = run.run(run_args(tmp_path / "injury", "--method", "copac-no-qupdate", "--seed", "1", "--injury-seed", "7"))
    assert injury["healthy_return"] == base["healthy_return"] and injury["injured_return"] != base["injured_return"]
    config = yaml.safe_load((tmp_path / "injury" / "run" / "config.yaml").read_text())
    assert (config["injury_seed"], config["stim_seed"], config["learner_seed"]) == (7, 1, 1)
