"""The offline critic (docs/spec.md §8): the healthy-brain dataset, CQL-SAC from Python, run --method
copac-offline and its missing-critic error."""

import json

import numpy as np
import pytest

import copac_cpp
from copac_cpp import brains
from copac_cpp.experiments import run, train_offline_q


def test_dataset_round_trips_through_npz(tmp_path):
    data = train_offline_q.collect("Pendulum-v1", episodes=3, sample_actions=True, seed=0)
    assert data["obs"].shape == (600, 3) and data["action"].shape == (600, 1)
    assert data["obs"].dtype == np.float32 and data["terminated"].dtype == np.bool_
    assert np.abs(data["action"]).max() <= 1.0
    assert data["truncated"].sum() == 3 and not data["terminated"].any()  # Pendulum only times out
    # consecutive transitions chain: next_obs of a step is the obs of the next one within an episode
    np.testing.assert_array_equal(data["next_obs"][:199], data["obs"][1:200])
    path = tmp_path / "dataset.npz"
    train_offline_q.save_dataset(path, data)
    back = train_offline_q.load_dataset(path)
    for k, v in data.items():
        np.testing.assert_array_equal(back[k], v)
        assert back[k].dtype == v.dtype
    # sampled actions differ from the deterministic brain's
    det = train_offline_q.collect("Pendulum-v1", episodes=1, sample_actions=False, seed=0)
    assert not np.allclose(det["action"], data["action"][:200])
    np.savez(tmp_path / "bad.npz", **{k: v for k, v in data.items() if k != "reward"})
    with pytest.raises(ValueError, match="'reward' is missing"):
        train_offline_q.load_dataset(tmp_path / "bad.npz")


def test_train_offline_q_writes_and_installs_critics(tmp_path):
    summary = train_offline_q.main(
        [
            *"--task Pendulum-v1 --episodes 2 --steps 3 --eval-episodes 1 --out".split(),
            str(tmp_path / "q"),
            "--install",
            str(tmp_path / "offline"),
        ]
    )
    for name in ("actor", "critic0", "critic1"):
        net = copac_cpp.Mlp.load(str(tmp_path / "offline" / "Pendulum-v1" / f"{name}.mlp"))
        assert net.sizes[1:-1] == [256, 256]
    assert copac_cpp.Mlp.load(str(tmp_path / "q" / "critic0.mlp")).sizes == [4, 256, 256, 1]
    assert summary["transitions"] == 400 and summary["steps"] == 3
    assert np.isfinite(summary["final"]["critic_loss"])
    assert json.loads((tmp_path / "q" / "summary.json").read_text())["steps"] == 3


def test_cql_learner_rejects_bad_data():
    learner = copac_cpp.Cql(3, 1, copac_cpp.CqlSettings(hidden=[8], batch_size=4))
    obs = np.zeros((10, 3), np.float32)
    with pytest.raises(ValueError, match="action should have shape"):
        learner.set_dataset(obs, np.zeros((10, 2), np.float32), np.zeros(10, np.float32), obs, np.zeros(10, bool))
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        learner.set_dataset(obs, np.full((10, 1), 2.0, np.float32), np.zeros(10, np.float32), obs, np.zeros(10, bool))
    with pytest.raises(ValueError, match="num_sampled"):
        copac_cpp.CqlSettings(num_sampled=0)


def test_copac_offline_needs_an_offline_critic(tmp_path, monkeypatch):
    monkeypatch.setattr(brains, "MODELS", tmp_path / "none")
    monkeypatch.setattr(brains, "TRAINED", tmp_path / "none")
    args = run.parse_args(
        [
            *"--task Pendulum-v1 --method copac-offline --episodes 1 --eval-episodes 1 --out".split(),
            str(tmp_path / "run"),
        ]
    )
    with pytest.raises(FileNotFoundError, match="train_offline_q --task Pendulum-v1"):
        run.run(args)


def test_copac_offline_uses_the_offline_critic(tmp_path, monkeypatch):
    """A tiny end-to-end run on a freshly trained offline critic under TRAINED (packaged ones masked)."""
    train_offline_q.main(
        [
            *"--task Pendulum-v1 --episodes 2 --steps 2 --eval-episodes 1 --out".split(),
            str(tmp_path / "q"),
            "--install",
            str(tmp_path / "trained" / "offline"),
        ]
    )
    real_models = brains.MODELS
    monkeypatch.setattr(brains, "TRAINED", tmp_path / "trained")
    critics = {}
    original = copac_cpp.CopacAgent

    def spy(task_id, root, stim_dim, q1, q2, *rest):
        critics["sizes"] = q1.sizes
        return original(task_id, root, stim_dim, q1, q2, *rest)

    monkeypatch.setattr(run._core, "CopacAgent", spy)
    # the world actor and critics stay packaged; only offline/ is missing from MODELS
    masked = tmp_path / "models"
    (masked).mkdir()
    (masked / "world").symlink_to(real_models / "world")
    monkeypatch.setattr(brains, "MODELS", masked)
    args = run.parse_args(
        [
            *"--task Pendulum-v1 --method copac-offline --episodes 1 --eval-episodes 1 --out".split(),
            str(tmp_path / "run"),
        ]
    )
    summary = run.run(args)
    assert critics["sizes"] == [4, 256, 256, 1]  # the 256-256 offline critic, not the 32-32 world one
    assert summary["method"] == "copac-offline" and len(summary["eval_returns"]) == 2
