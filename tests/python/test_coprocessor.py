"""The coprocessor MDPs as Gymnasium envs: check_env, world actions, envelope, inspection, errors."""

import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import copac_cpp

GYM_TASKS = ["Pendulum-v1", "LunarLander-v2", "Swimmer-v4", "Reacher-v4", "InvertedDoublePendulum-v4"]


@pytest.mark.parametrize("task_id", GYM_TASKS)
def test_coprocessor_env_passes_check_env(task_id):
    env = copac_cpp.coprocessor_env(task_id, brain="mlp", lesion=0.5, stim_dim=2, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check_env(env, skip_render_check=True)
    assert env.action_space.shape == (2,) and env.action_space.high[0] == 5.0


def test_world_action_envelope_events_and_inspection():
    env = copac_cpp.coprocessor_env("Pendulum-v1", lesion=0.5, stim_dim=3, seed=4)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, -2.0, 0.5]))
    assert info["world_action"].shape == (1,) and abs(info["world_action"][0]) <= 2.0
    assert info["envelope_events"] == 0
    _, _, _, _, info = env.step(np.array([9.0, np.nan, 0.0]))
    np.testing.assert_array_equal(info["applied_stimulation"], [0.0, 0.0, 0.0])  # non-finite: no stimulation
    _, _, _, _, info = env.step(np.array([9.0, 0.0, -7.0]))
    np.testing.assert_array_equal(info["applied_stimulation"], [5.0, 0.0, -5.0])
    assert info["envelope_events"] == 2
    state = env.brain_state()
    assert state["kind"] == "mlp" and len(state["stim_units"]) == 3
    assert state["lesion_mask"].shape == (32, 32) and int((state["lesion_mask"] == 0).sum()) == 512


def test_injury_hurts_and_stimulation_changes_the_world_action():
    def unstimulated_return(lesion):
        env = copac_cpp.coprocessor_env("Pendulum-v1", lesion=lesion, seed=0)
        total = 0.0
        for episode in range(3):
            env.reset(seed=100 + episode)
            done = False
            while not done:
                _, r, term, trunc, _ = env.step(np.zeros(2))
                total += r
                done = term or trunc
        return total / 3

    assert unstimulated_return(0.5) < unstimulated_return(0.0) - 200
    env = copac_cpp.coprocessor_env("Pendulum-v1", lesion=0.5, seed=0)
    env.reset(seed=3)
    a = env.step(np.zeros(2))[4]["world_action"]
    env.reset(seed=3)
    b = env.step(np.array([4.0, -4.0]))[4]["world_action"]
    assert not np.allclose(a, b)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="stim_dim"):
        copac_cpp.coprocessor_env("Pendulum-v1", stim_dim=40)  # hidden layer 2 has 32 units
    with pytest.raises(ValueError, match="lesion"):
        copac_cpp.coprocessor_env("Pendulum-v1", lesion=1.5)
    with pytest.raises(ValueError, match="brain"):
        copac_cpp.coprocessor_env("Pendulum-v1", brain="transformer")
    with pytest.raises(FileNotFoundError, match="mrnn/Pendulum-v1.rnn.*MyoSuite"):  # no modular RNN for Pendulum
        copac_cpp.coprocessor_env("Pendulum-v1", brain="mrnn")
    env = copac_cpp.coprocessor_env("Swimmer-v4")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="stimulation.size should be 2"):
        env.step(np.zeros(3))
    with pytest.raises(FileNotFoundError, match="train_world_sac"):
        copac_cpp.brains.world_actor("NoSuchTask-v0")


def test_model_env_steps_the_task_with_the_brain_model():
    f_hat = copac_cpp.Mlp([3 + 2, 64, 32, 8, 1], hidden="relu", output="tanh", seed=0)
    env = copac_cpp.model_env("Pendulum-v1", f_hat)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1.0, -1.0]))
    expected = 2.0 * f_hat.forward(np.concatenate([obs, [1.0, -1.0]])[None].astype(np.float32))[0, 0]
    assert info["world_action"][0] == pytest.approx(expected, abs=1e-5)  # rescaled to [-2, 2]


def test_modular_rnn_brain_inspection():
    rnn = copac_cpp.ModularRnn(9, 6, head_hidden=[32], seed=1)
    topology = rnn.topology
    assert topology[:100, 200:].sum() == 0 and topology[200:, :100].sum() == 0
    rnn.silence_fraction("M1", 0.5, 3)
    assert int((rnn.unit_mask[:100] == 0).sum()) == 50
    with pytest.raises(ValueError, match="module"):
        rnn.silence_fraction("V1", 0.5, 3)
    mdp = copac_cpp.CoprocessorMdp.with_mrnn_brain(
        "myoElbowPose1D6MRandom-v0",
        str(copac_cpp.assets.model_root()),
        rnn,
        copac_cpp.ElectrodeSettings.preset("icml", 2),
        copac_cpp.EnvelopeSettings(),
    )
    mdp.reset(0)
    obs, reward, *_, info = mdp.step(np.array([5.0, 5.0]))
    state = mdp.brain_state()
    assert state["kind"] == "mrnn"
    np.testing.assert_allclose(state["electrode_weights"].sum(axis=0), [1.0, 1.0], rtol=1e-5)
    assert state["rates"].shape == (300,) and np.all(state["rates"][:100][state["unit_mask"][:100] == 0] == 0)
    assert np.all(info["world_action"] >= -1) and np.all(info["world_action"] <= 1)


def test_brain_model_learns_a_brain_and_grid_search_uses_it():
    """f-hat fitted on a lesioned Pendulum brain's own transitions, then the grid argmax."""
    env = copac_cpp.coprocessor_env("Pendulum-v1", lesion=0.5, seed=0)
    model = copac_cpp.BrainModel(3, 2, np.array([-2.0]), np.array([2.0]), seed=0)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    for _ in range(400):
        stim = rng.uniform(-5, 5, size=2)
        next_obs, _, _, truncated, info = env.step(stim)
        model.add(obs, info["applied_stimulation"], info["world_action"])
        obs = next_obs if not truncated else env.reset()[0]
    epochs, loss = model.fit()
    assert len(model) == 400 and 1 <= epochs <= 75 and loss < 0.05
    q1, q2 = copac_cpp.brains.world_critics("Pendulum-v1")
    search = copac_cpp.GridSearch(3, 2, points_per_dim=20)
    stim, value = search.argmax(obs, model.net, q1, q2)
    assert stim.shape == (2,) and np.all(np.abs(stim) <= 5) and np.isfinite(value)
    with pytest.raises(ValueError, match="obs.size should be 3"):
        search.argmax(np.zeros(4), model.net, q1, q2)
    with pytest.raises(ValueError, match="world_action"):
        model.add(obs, np.zeros(2), np.zeros(2))


def test_the_mbar_is_composed_in_cpp_from_the_brain_registry():
    assert copac_cpp.brain_names()[:2] == ["mlp", "mrnn"]
    setup = copac_cpp.coprocessor.mbar_setup("Pendulum-v1", "mlp", 0.5, 2, injury_seed=3, stim_seed=4)
    assert (setup.task_id, setup.brain, setup.lesion, setup.injury_seed, setup.stim_seed) == (
        "Pendulum-v1",
        "mlp",
        0.5,
        3,
        4,
    )
    assert setup.network_roots == copac_cpp.brains.network_roots() and setup.electrode_layout is None
    composed = copac_cpp._core.make_coprocessor_mdp(setup)
    through_python = copac_cpp.coprocessor.make_coprocessor_mdp(
        "Pendulum-v1", "mlp", 0.5, 2, injury_seed=3, stim_seed=4
    )
    assert list(composed.brain_state()["stim_units"]) == list(through_python.brain_state()["stim_units"])
    with pytest.raises(ValueError, match=r"BrainSpec.lesion should be in \[0, 1\], got 1.5"):
        copac_cpp.coprocessor.mbar_setup("Pendulum-v1", "mlp", 1.5)
    with pytest.raises(
        ValueError, match=r"MbarSetup.brain should be a registered brain \(mlp, mrnn\), got 'transformer'"
    ):
        copac_cpp.coprocessor.mbar_setup("Pendulum-v1", "transformer")
    with pytest.raises(ValueError, match="BrainSpec.stim_dim should be >= 1, got 0"):
        copac_cpp.coprocessor.mbar_setup("Pendulum-v1", "mlp", 0.5, 0)
