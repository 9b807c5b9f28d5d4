"""The config layer (copac_cpp.experiments.config): dataclasses from the CLI, YAML or Python."""

import pickle

import pytest
import yaml

from copac_cpp.experiments import run, train_sac


def test_a_config_file_supplies_options_and_flags_override_it(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump({"task": "Reacher-v4", "method": "sac", "episodes": 3, "mbpo-sac-hidden": [64]}))
    config = run.parse_args(["--config", str(path), "--episodes", "7", "--out", "x"])
    assert (config.task, config.method, config.episodes, config.mbpo_sac_hidden, config.out) == (
        "Reacher-v4",
        "sac",
        7,
        [64],
        "x",
    )
    assert config == run.RunConfig(task="Reacher-v4", method="sac", episodes=7, mbpo_sac_hidden=[64], out="x")


def test_a_runs_config_yaml_reads_back_as_the_same_configuration(tmp_path):
    config = run.RunConfig(
        task="Pendulum-v1", method="copac-no-qupdate", episodes=1, eval_episodes=1, out=str(tmp_path / "a")
    )
    run.run(config)
    again = run.parse_args(["--config", str(tmp_path / "a" / "config.yaml")])
    seeds = run.seeds(config)
    assert again == run.RunConfig(**{**vars(config), **seeds, "brain": "mlp"})  # written resolved
    assert run.seeds(again) == seeds


@pytest.mark.parametrize(
    "content, message",
    [
        ({"task": "Pendulum-v1", "out": "x", "lesoin": 0.5}, "unknown option 'lesoin'; options: brain"),
        ([1, 2], "should be a mapping of option names to values"),
        ({"task": "Pendulum-v1", "out": "x", "method": "nope"}, "--method: 'nope' is not one of copac"),
        ({"task": "Pendulum-v1", "out": "x", "episodes": "many"}, "--episodes: invalid int value"),
    ],
)
def test_bad_config_files_are_named(tmp_path, capsys, content, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(content))
    with pytest.raises(SystemExit):
        run.parse_args(["--config", str(path)])
    assert message in capsys.readouterr().err


def test_a_missing_config_file_is_named(capsys):
    with pytest.raises(SystemExit):
        run.parse_args(["--config", "/nonexistent/run.yaml"])
    assert "--config /nonexistent/run.yaml: no such file" in capsys.readouterr().err


def test_configs_built_in_python_check_choices_pickle_and_are_independent():
    with pytest.raises(ValueError, match="--method: 'nope' is not one of"):
        run.RunConfig(task="Pendulum-v1", method="nope", out="x")
    with pytest.raises(TypeError):
        run.RunConfig(method="sac")  # task and out are required
    a, b = run.RunConfig(task="Pendulum-v1", out="x"), run.RunConfig(task="Pendulum-v1", out="x")
    a.mbpo_sac_hidden.append(1)  # list defaults are per instance
    assert b.mbpo_sac_hidden == [512, 512]
    assert pickle.loads(pickle.dumps(b)) == b
    with pytest.raises(ValueError, match="--keep-best needs --eval-every"):
        train_sac.train(train_sac.TrainSacConfig(task="Pendulum-v1", steps=10, out="x", keep_best=True))
