"""The Python face of SAC: the learner, the C++ trainer, the train_sac command and its files."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest
import yaml

import copac_cpp
from copac_cpp import task_table
from copac_cpp.experiments import train_sac


def small_settings(**kw):
    return copac_cpp.SacSettings(hidden=[32, 32], batch_size=32, buffer_size=5000, **kw)


def test_trainer_runs_in_chunks_and_evaluates():
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", small_settings(seed=1))
    first = trainer.run(250)
    second = trainer.run(250)
    assert trainer.env_steps == 500 and second["env_steps"] == 500
    assert first["updates"] == 150 and second["updates"] == 250
    assert len(first["episode_returns"]) + len(second["episode_returns"]) == 2  # 200-step episodes
    returns = trainer.evaluate(copac_cpp.make_task("Pendulum-v1"), 3, 7)
    assert len(returns) == 3 and all(np.isfinite(returns))


def test_learner_step_by_step_matches_bad_input_checks():
    sac = copac_cpp.Sac(3, 1, small_settings(seed=0))
    obs = np.array([1.0, 0.0, 0.5])
    for _ in range(40):
        sac.observe(obs, sac.random_action(), -1.0, obs, False)
    stats = sac.update()
    assert set(stats) == {"critic_loss", "actor_loss", "alpha", "entropy"}
    action = sac.act(obs, deterministic=True)
    assert action.shape == (1,) and -1 <= action[0] <= 1
    with pytest.raises(ValueError, match="obs should be a 1-D array of size 3"):
        sac.act(np.zeros(4))
    with pytest.raises(ValueError, match="not finite"):
        sac.observe(obs * np.nan, action, 0.0, obs, False)
    with pytest.raises(ValueError, match="reward is not finite"):
        sac.observe(obs, action, float("inf"), obs, False)
    q = sac.q_value(np.zeros((5, 3), dtype=np.float32), np.zeros((5, 1), dtype=np.float32))
    assert q.shape == (5,)


def test_settings_are_validated():
    with pytest.raises(ValueError, match="batch_size"):
        copac_cpp.SacSettings(batch_size=0)
    with pytest.raises(ValueError, match="tau"):
        copac_cpp.SacSettings(tau=2.0)


@pytest.mark.parametrize("cls", [copac_cpp.SacSettings, copac_cpp.CqlSettings, copac_cpp.MbpoSettings])
def test_settings_keywords_name_what_is_wrong(cls):
    name = cls.__name__
    with pytest.raises(TypeError, match=rf"{name}\(\) has no keyword 'hiden'; its keywords: .*threads"):
        cls(hiden=[8])
    with pytest.raises(TypeError, match=rf"{name}.seed cannot be -1"):
        cls(seed=-1)
    with pytest.raises(TypeError, match="keyword arguments only"):
        cls(1)
    # the docstring's defaults are the C++ struct's, and a keyword sets its attribute
    assert f"{name}(" in cls.__init__.__doc__ and "threads=1" in cls.__init__.__doc__
    assert cls(threads=2).threads == 2 and cls().threads == 1


def test_sac_settings_defaults_come_from_cpp():
    s = copac_cpp.SacSettings()
    assert (s.hidden, s.batch_size, s.learning_starts, s.buffer_size) == ([256, 256], 256, 100, 1_000_000)
    assert s.lr == pytest.approx(3e-4) and "lr=0.0003," in copac_cpp.SacSettings.__init__.__doc__
    assert copac_cpp.SacSettings(target_entropy=-2.0).as_dict()["target_entropy"] == -2.0
    assert copac_cpp.SacSettings().as_dict()["target_entropy"] == "-act_dim"


def test_trainer_checkpoint_round_trip_and_corruption(tmp_path):
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", small_settings(seed=2))
    trainer.run(300)
    path = tmp_path / "run.ckpt"
    trainer.save(str(path))
    resumed = copac_cpp.SacTrainer.load(str(path), "Pendulum-v1", "")
    assert resumed.env_steps == 300
    a, b = trainer.run(100), resumed.run(100)
    assert a["critic_loss"] == b["critic_loss"]
    data = path.read_bytes()
    (tmp_path / "cut.ckpt").write_bytes(data[: len(data) // 2])
    with pytest.raises(RuntimeError, match="truncated"):
        copac_cpp.SacTrainer.load(str(tmp_path / "cut.ckpt"), "Pendulum-v1", "")
    with pytest.raises(RuntimeError, match="is for task 'Pendulum-v1'"):
        copac_cpp.SacTrainer.load(str(path), "Reacher-v4", str(copac_cpp.assets.model_root()))


def test_two_threads_resume_a_one_thread_run_with_the_same_results(tmp_path):
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", small_settings(seed=4))
    trainer.run(300)
    path = tmp_path / "run.ckpt"
    trainer.save(str(path))
    resumed = copac_cpp.SacTrainer.load(str(path), "Pendulum-v1", "", threads=2)
    assert resumed.sac.settings.threads == 2
    a, b = trainer.run(200), resumed.run(200)
    assert a["critic_loss"] == b["critic_loss"] and a["actor_loss"] == b["actor_loss"]
    with pytest.raises(ValueError, match="threads should be 1 or 2"):
        copac_cpp.SacTrainer.load(str(path), "Pendulum-v1", "", threads=4)


def test_resuming_with_a_larger_buffer_keeps_the_saved_transitions(tmp_path):
    settings = copac_cpp.SacSettings(hidden=[16, 16], batch_size=32, buffer_size=200, seed=1)
    trainer = copac_cpp.SacTrainer("Pendulum-v1", "", settings)
    trainer.run(300)  # the 200-slot buffer has wrapped
    path = tmp_path / "run.ckpt"
    trainer.save(str(path))
    grown = copac_cpp.SacTrainer.load(str(path), "Pendulum-v1", "", buffer_size=1000)
    assert grown.sac.settings.buffer_size == 1000 and grown.sac.buffer_size == 200
    grown.run(300)
    assert grown.sac.buffer_size == 500
    kept = copac_cpp.SacTrainer.load(str(path), "Pendulum-v1", "", buffer_size=50)  # never shrinks
    assert kept.sac.settings.buffer_size == 200


def test_train_sac_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "run"
    summary = train_sac.main(
        [
            *"--task Pendulum-v1 --steps 600 --hidden 16 16 --batch-size 32 --seed 3".split(),
            *"--eval-episodes 2 --chunk 250 --out".split(),
            str(out),
        ]
    )
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["task"] == "Pendulum-v1" and config["hidden"] == [16, 16]
    rows = list(csv.DictReader(open(out / "progress.csv")))
    assert [int(r["step"]) for r in rows] == [200, 400, 600]
    assert set(train_sac.PROGRESS_FIELDS) == set(rows[0])
    stored = json.loads((out / "summary.json").read_text())
    assert stored == summary
    for key in ("eval_return_mean", "eval_return_std", "wall_s", "env_steps", "updates_per_s"):
        assert stored[key] is not None
    assert stored["env_steps"] == 600 and len(stored["eval_returns"]) == 2
    assert f"{stored['eval_return_mean']:.1f}" in capsys.readouterr().out
    # the saved networks load as standalone MLPs: actor 3 -> 16 -> 16 -> 2 (mean, log_std)
    assert copac_cpp.Mlp.load(str(out / "actor.mlp")).sizes == [3, 16, 16, 2]
    assert copac_cpp.Mlp.load(str(out / "critic1.mlp")).sizes == [4, 16, 16, 1]
    # resuming to a larger budget continues the saved run; rows logged after the checkpoint
    # (a run stopped between checkpoints) are dropped, since the resumed run repeats them
    with open(out / "progress.csv", "a") as f:
        f.write(",".join(["700"] + ["0"] * (len(train_sac.PROGRESS_FIELDS) - 1)) + "\n")
    resume = "--task Pendulum-v1 --steps 800 --hidden 16 16 --batch-size 32 --seed 3 --eval-episodes 1 --resume".split()
    resumed = train_sac.main([*resume, "--out", str(out)])
    assert resumed["updates"] == 700
    # resuming at the budget already reached only evaluates and saves
    again = train_sac.main([*resume, "--out", str(out)])
    assert again["updates"] == 700 and again["updates_per_s"] is None
    # ... and its progress rows follow the first run's
    rows = list(csv.DictReader(open(out / "progress.csv")))
    assert [int(r["step"]) for r in rows] == [200, 400, 600, 800]
    # a resume with other network sizes than the checkpoint's refuses and says which
    with pytest.raises(SystemExit, match=r"config.yaml holds networks with hidden sizes \[16, 16\], --hidden asks"):
        train_sac.main([*"--task Pendulum-v1 --steps 900 --hidden 32 32 --seed 3 --out".split(), str(out), "--resume"])


def test_train_sac_learning_curve_does_not_perturb_training(tmp_path):
    common = [
        *"--task Pendulum-v1 --steps 600 --hidden 16 16 --batch-size 32 --seed 2".split(),
        *"--eval-episodes 2 --chunk 100".split(),
    ]
    plain = train_sac.main(common + ["--out", str(tmp_path / "plain")])
    curved = train_sac.main(common + ["--out", str(tmp_path / "curve"), "--eval-every", "250"])
    rows = list(csv.DictReader(open(tmp_path / "curve" / "evaluations.csv")))
    assert [int(r["step"]) for r in rows] == [300, 500]  # the first chunk ends past each multiple
    assert plain["eval_returns"] == curved["eval_returns"]

    def returns(name):
        return [r["episode_return"] for r in csv.DictReader(open(tmp_path / name / "progress.csv"))]

    assert returns("plain") == returns("curve")
    # --keep-best: the best-evaluated networks, which evaluate to the curve's best
    best_run = tmp_path / "best"
    kept = train_sac.main(common + ["--out", str(best_run), "--eval-every", "100", "--keep-best"])
    curve = {int(r["step"]): float(r["eval_return_mean"]) for r in csv.DictReader(open(best_run / "evaluations.csv"))}
    assert kept["best"]["eval_return_mean"] == max(curve.values())
    assert curve[kept["best"]["step"]] == max(curve.values())
    assert copac_cpp.Mlp.load(str(best_run / "best" / "critic0.mlp")).sizes == [4, 16, 16, 1]
    assert not (tmp_path / "best" / "best.new").exists()


def test_a_resumed_run_keeps_only_a_best_from_before_its_checkpoint(tmp_path):
    assert train_sac.best_so_far(tmp_path, 1000) == float("-inf")  # none kept yet
    (tmp_path / "best.json").write_text('{"step": 500, "eval_return_mean": 12.5}')
    assert train_sac.best_so_far(tmp_path, 600) == 12.5
    assert train_sac.best_so_far(tmp_path, 400) == float("-inf")


def test_train_sac_on_a_python_task(tmp_path):
    summary = train_sac.main(
        [
            *"--task LunarLander-v2 --steps 300 --hidden 16 16 --batch-size 32 --eval-episodes 1".split(),
            *"--out".split(),
            str(tmp_path),
        ]
    )
    assert summary["updates"] == 200 and summary["eval_return_mean"] is not None


def test_train_sac_on_the_task_seen_late(tmp_path):
    """--obs-delay 2: the actor reads the observation of 2 steps ago and the 2 actions since, the
    learning curve and the kept best work from Python, and resuming is refused (no checkpoint of
    the Python loop's state)."""
    common = "--task Pendulum-v1 --steps 400 --hidden 16 16 --batch-size 32 --eval-episodes 1 --obs-delay 2"
    summary = train_sac.main([*common.split(), "--eval-every", "200", "--keep-best", "--out", str(tmp_path)])
    assert copac_cpp.Mlp.load(str(tmp_path / "actor.mlp")).input_size == 3 + 2 * 1
    curve = list(csv.DictReader(open(tmp_path / "evaluations.csv")))
    assert [int(r["step"]) for r in curve] == [200, 400]
    assert summary["best"]["eval_return_mean"] == max(float(r["eval_return_mean"]) for r in curve)
    for bad in ("--resume", "--obs-delay -1", "--obs-delay 0 --action-rate-cost 1"):
        with pytest.raises(SystemExit):
            train_sac.main([*common.split(), *bad.split(), "--out", str(tmp_path / "bad")])


def test_train_sac_rejects_unknown_task(tmp_path):
    with pytest.raises(SystemExit):
        train_sac.main(["--task", "Nope-v0", "--steps", "10", "--out", str(tmp_path)])


def test_train_world_sac_resumes_short_runs_and_installs_the_best(tmp_path, monkeypatch):
    from copac_cpp.experiments import train_world_sac

    monkeypatch.setitem(task_table.BY_ID, "Pendulum-v1", replace(task_table.info("Pendulum-v1"), sac_budget=300))
    command = [
        *"--suite gym --tasks Pendulum-v1 --seeds 0 --out".split(),
        str(tmp_path / "runs"),
        *"--eval-every 100 --keep-best --install".split(),
        str(tmp_path / "models"),
    ]
    train_world_sac.main(command)
    run = tmp_path / "runs" / "Pendulum-v1" / "seed0"
    installed = tmp_path / "models" / "Pendulum-v1" / "actor.mlp"
    assert installed.read_bytes() == (run / "best" / "actor.mlp").read_bytes()
    monkeypatch.setitem(
        task_table.BY_ID, "Pendulum-v1", replace(task_table.info("Pendulum-v1"), sac_budget=400)
    )  # a larger budget
    train_world_sac.main(command)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["env_steps"] == 400 and summary["updates"] == 300  # resumed, not restarted
    steps = [int(r["step"]) for r in csv.DictReader(open(run / "evaluations.csv"))]
    assert steps == [300, 400]  # one per chunk that crossed a multiple of 100


def test_learning_curve_table_groups_steps_into_windows(tmp_path):
    from copac_cpp.experiments import learning_curve

    (tmp_path / "progress.csv").write_text("step,episode_return\n500,1.0\n1000,3.0\n1500,10.0\n")
    (tmp_path / "evaluations.csv").write_text("step,eval_return_mean\n1000,5.0\n2000,7.0\n")
    rows = learning_curve.main([str(tmp_path), "--window", "1000"]).splitlines()[2:]
    assert rows == ["| 0k-1k | 2 | 2.0 | 1 | 5.0 | 5.0 |", "| 1k-2k | 1 | 10.0 | 1 | 7.0 | 7.0 |"]
