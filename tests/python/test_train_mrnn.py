"""train_mrnn: what BPTT fits is what the brain does in closed loop, the DAgger and DART episodes
are the episodes they claim to be, the kept brain is the best one selected, and a tiny run works."""

import json
import pickle

import numpy as np
import pytest

import copac_cpp
from copac_cpp import brains
from copac_cpp.experiments import train_mrnn as tm

ELBOW = "myoElbowPose1D6MRandom-v0"


@pytest.fixture(scope="module")
def elbow():
    task = copac_cpp.make_task(ELBOW)
    return task, tm.Expert(brains.world_actor(ELBOW), task.act_dim)


def small_rnn(task, seed=0):
    return copac_cpp.ModularRnn(task.obs_dim, task.act_dim, units_per_module=100, head_hidden=[32], seed=seed)


def test_bptt_forward_is_the_closed_loop_brain(elbow):
    """train_sequences' loss against the actions the brain took in M-bar along the observations
    it saw is zero: same initial state, input, step alignment and output range. If this fails,
    a low imitation loss says nothing about the closed loop."""
    task, _ = elbow
    rnn = small_rnn(task, 3)
    mdp = copac_cpp.CoprocessorMdp.with_mrnn_brain(
        ELBOW,
        str(copac_cpp.assets.model_root()),
        rnn,
        copac_cpp.ElectrodeSettings.preset("icml", 2),
        copac_cpp.EnvelopeSettings(),
    )
    obs, seqs, actions, done = mdp.reset(7), [], [], False
    while not done:
        seqs.append(obs)
        obs, _, terminated, truncated, info = mdp.step(np.zeros(2))
        actions.append(info["world_action"])
        done = terminated or truncated
    seqs, actions = np.array(seqs, np.float32), np.array(actions, np.float32)
    steps = len(seqs)
    assert actions.std() > 0.01  # the check below would be empty for a constant brain
    loss = tm.copy_rnn(rnn).train_sequences(seqs.reshape(1, -1), actions.reshape(1, -1), steps)
    assert loss < 1e-10
    shifted = np.concatenate([actions[1:], actions[-1:]])  # one step late: clearly not zero
    assert tm.copy_rnn(rnn).train_sequences(seqs.reshape(1, -1), shifted.reshape(1, -1), steps) > 1e-6


def test_mixed_episode_is_the_rnn_at_beta_0_and_the_expert_at_beta_1(elbow):
    task, expert = elbow
    rnn = small_rnn(task, 4)
    rng = np.random.default_rng(0)
    obs_rnn, ret_rnn = tm.rnn_episode(ELBOW, rnn, 11)
    obs_mixed, _, ret_mixed = tm.mixed_episode(task, rnn, expert, 11, 0.0, rng)
    np.testing.assert_array_equal(obs_rnn, obs_mixed)
    assert ret_rnn == ret_mixed
    obs_exp, act_exp, ret_exp = tm.expert_episode(task, expert, 11)
    obs_mixed, act_mixed, ret_mixed = tm.mixed_episode(task, rnn, expert, 11, 1.0, rng)
    np.testing.assert_array_equal(obs_exp, obs_mixed)
    np.testing.assert_array_equal(act_exp, act_mixed)
    assert ret_exp == ret_mixed
    # halfway: neither
    obs_half, _, _ = tm.mixed_episode(task, rnn, expert, 11, 0.5, rng)
    assert not np.array_equal(obs_half, obs_exp) and not np.array_equal(obs_half, obs_rnn)


def test_expert_noise_perturbs_the_states_not_the_labels(elbow):
    task, expert = elbow
    clean, _, _ = tm.expert_episode(task, expert, 5)
    noisy, _, _ = tm.expert_episode(task, expert, 5, 0.3, np.random.default_rng(1))
    assert np.array_equal(clean[0], noisy[0]) and not np.allclose(clean, noisy)
    # held noise: the executed action's offset from the expert's is redrawn every `hold` steps
    recorder = Recorder(task)
    held, executed, _ = tm.expert_episode(recorder, expert, 5, 0.05, np.random.default_rng(1), hold=20)
    draws = np.random.default_rng(1)
    offsets = np.repeat([0.05 * draws.standard_normal(task.act_dim) for _ in range(5)], 20, axis=0)
    np.testing.assert_allclose(recorder.actions, np.clip(expert(held) + offsets, -1, 1), atol=1e-5)
    assert not np.allclose(offsets[0], offsets[20])
    np.testing.assert_allclose(executed, recorder.actions, atol=1e-12)  # the episode's actions: the ones executed


class Recorder:
    """A task that records the actions it is given."""

    def __init__(self, task):
        self.task, self.actions = task, []
        self.obs_dim, self.act_dim, self.max_episode_steps = task.obs_dim, task.act_dim, task.max_episode_steps
        self.act_low, self.act_high = task.act_low, task.act_high

    def reset(self, seed):
        return self.task.reset(seed)

    def step(self, action):
        self.actions.append(np.array(action))
        return self.task.step(action)


def test_selector_keeps_the_best_brain_not_the_last(elbow):
    task, _ = elbow
    good = brains.healthy_mrnn(ELBOW)  # the packaged brain: far better than an untrained one
    bad = small_rnn(task, 5)  # untrained
    select = tm.Selector(ELBOW, 2)
    r_good = select(good, 0, 0)
    r_bad = select(bad, 1, 0)
    assert r_good > r_bad
    assert select.where == (0, 0) and select.best_return == r_good
    assert pickle.dumps(select.best) == pickle.dumps(good)


def test_a_tiny_run_works_and_reports(tmp_path):
    summary = tm.main(
        [
            "--task",
            ELBOW,
            "--expert-episodes",
            "2",
            "--expert-noise",
            "0.1",
            "--epochs",
            "2",
            "--batch",
            "1",
            "--dagger-rounds",
            "1",
            "--dagger-episodes",
            "1",
            "--beta",
            "0.5",
            "--lr-decay",
            "0.5",
            "--select-episodes",
            "1",
            "--select-every",
            "1",
            "--eval-episodes",
            "1",
            "--out",
            str(tmp_path),
        ]
    )
    assert summary["sequences"] == 3 and summary["dropped_short_episodes"] == 0
    assert summary["selected"]["round"] in (0, 1)
    rnn = copac_cpp.ModularRnn.load(str(tmp_path / f"{ELBOW}.rnn"))
    assert rnn.obs_dim == 9 and rnn.act_dim == 6
    assert json.loads((tmp_path / "summary.json").read_text())["healthy_rnn_return_mean"] == pytest.approx(
        summary["healthy_rnn_return_mean"]
    )
    rows = (tmp_path / "progress.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2  # header, 2 epochs in each of 2 rounds


def test_a_run_can_start_from_a_saved_brain(elbow, tmp_path):
    task, _ = elbow
    start = small_rnn(task, 6)
    start.save(str(tmp_path / "start.rnn"))
    base = ["--task", ELBOW, "--expert-episodes", "1", "--epochs", "1", "--dagger-rounds", "0", "--eval-episodes", "1"]
    summary = tm.main(
        [*base, "--select-episodes", "1", "--init", str(tmp_path / "start.rnn"), "--out", str(tmp_path / "run")]
    )
    assert summary["selected"]["round"] == 0 and summary["selected"]["epoch"] in (-1, 0)  # the start is a candidate
    rnn = copac_cpp.ModularRnn.load(str(tmp_path / "run" / f"{ELBOW}.rnn"))
    np.testing.assert_array_equal(rnn.topology, start.topology)  # drawn with the start's seed 6, not --seed 0
    other = copac_cpp.ModularRnn(3, 1, units_per_module=100, head_hidden=[32], seed=0)
    other.save(str(tmp_path / "other.rnn"))
    with pytest.raises(SystemExit):  # a Pendulum-sized brain for the elbow
        tm.main([*base, "--init", str(tmp_path / "other.rnn"), "--out", str(tmp_path / "bad")])


def test_bad_options_are_named(tmp_path):
    with pytest.raises(SystemExit):
        tm.main(["--task", ELBOW, "--beta", "1.5", "--out", str(tmp_path)])


def test_delayed_expert_at_delay_0_is_the_expert(elbow):
    from copac_cpp.experiments import delayed_expert

    task, expert = elbow
    assert delayed_expert.delayed_episode(task, expert, 3, 0) == tm.expert_episode(task, expert, 3)[2]
    assert delayed_expert.delayed_episode(task, expert, 3, 2) != tm.expert_episode(task, expert, 3)[2]


def delayed_actor(task, delay, path):
    """An untrained actor of the width a `delay`-steps-late SAC actor has, saved to path."""
    actor = copac_cpp.Mlp([task.obs_dim + delay * task.act_dim, 16, 2 * task.act_dim], seed=delay)
    actor.save(str(path))
    return actor


def test_a_delayed_expert_labels_from_the_episode_it_saw(elbow, tmp_path):
    """A delayed expert drives on the observation of 2 steps ago and the actions since, and its
    labels for an episode are the actions it took on it: labelling reads the same inputs."""
    task, _ = elbow
    expert = tm.Expert(delayed_actor(task, 2, tmp_path / "actor.mlp"), task.act_dim, delay=2)
    obs, actions, _ = tm.expert_episode(task, expert, 4)
    labels = expert.label(obs[None], actions[None])[0]
    np.testing.assert_allclose(labels, actions, atol=1e-6)
    # it does read the actions in flight: other actions give other labels
    assert not np.allclose(expert.label(obs[None], np.zeros_like(actions)[None])[0], actions, atol=1e-3)


def test_a_tiny_run_with_a_delayed_expert(elbow, tmp_path):
    task, _ = elbow
    delayed_actor(task, 2, tmp_path / "actor.mlp")
    base = ["--task", ELBOW, "--expert", str(tmp_path / "actor.mlp"), "--expert-episodes", "2", "--epochs", "1"]
    base += ["--dagger-episodes", "1", "--select-episodes", "1", "--eval-episodes", "1"]
    summary = tm.main([*base, "--expert-delay", "2", "--out", str(tmp_path / "run")])
    assert summary["expert_delay"] == 2 and summary["sequences"] == 3
    assert summary["undelayed_world_sac_return_mean"] > 600  # the packaged world SAC policy
    with pytest.raises(SystemExit):  # the actor reads 21 inputs, not 15
        tm.main([*base, "--expert-delay", "1", "--out", str(tmp_path / "bad")])
    with pytest.raises(SystemExit):  # a delay without the actor trained for it
        tm.main(["--task", ELBOW, "--expert-delay", "2", "--out", str(tmp_path / "bad")])
