"""A brain's state as an API: get / set (clone) it, and f for one step from a given state without
advancing anything, on the M-bar, on a StimulatedBrain and through the Gymnasium env."""

import numpy as np
import pytest

import copac_cpp
from copac_cpp.coprocessor import coprocessor_env, injured_mrnn, make_coprocessor_mdp

ELBOW = "myoElbowPose1D6MRandom-v0"


def recorded_episode(steps=60, seed=3):
    """Observations and stimulations of a real M-bar episode (bryan electrodes, decay 0.3)."""
    mdp = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 16, 1, "bryan")
    rng = np.random.default_rng(seed)
    obs, observations, stims = mdp.reset(seed), [], []
    for _ in range(steps):
        stim = rng.uniform(-6, 6, 16)  # some beyond the envelope's box
        observations.append(obs)
        stims.append(stim)
        obs = mdp.step(stim)[0]
    return observations, stims


def stimulated_mrnn():
    task = copac_cpp.make_task(ELBOW)
    return copac_cpp.StimulatedBrain.with_mrnn_brain(
        injured_mrnn(ELBOW, 0.5, 1),
        task.act_low,
        task.act_high,
        copac_cpp.ElectrodeLayout.preset("bryan", 16),
        copac_cpp.EnvelopeSettings(max_slew=2.0),
    )


def act_all(brain, observations, stims):
    return np.array([brain.act(o, c)[0] for o, c in zip(observations, stims)])


def test_clone_round_trip_gives_identical_steps():
    observations, stims = recorded_episode()
    a = stimulated_mrnn()
    a.reset(0)
    act_all(a, observations[:30], stims[:30])
    state, envelope = a.get_brain_state(), a.get_envelope_state()
    assert state.shape == (a.brain_state_size,) == (700,) and state.dtype == np.float64
    assert np.any(state[600:] != 0)  # the electrodes' carried-over current is part of the state
    original = act_all(a, observations[30:], stims[30:])
    # back in time on the same brain
    a.set_brain_state(state)
    a.set_envelope_state(envelope)
    np.testing.assert_array_equal(a.get_brain_state(), state)
    np.testing.assert_array_equal(act_all(a, observations[30:], stims[30:]), original)
    # into another brain with another past
    b = stimulated_mrnn()
    b.reset(5)
    act_all(b, observations[:7], stims[:7])
    b.set_brain_state(state)
    b.set_envelope_state(envelope)
    np.testing.assert_array_equal(act_all(b, observations[30:], stims[30:]), original)
    # the envelope's state is separate: without it the slew limit starts elsewhere
    c = stimulated_mrnn()
    c.reset(0)
    c.set_brain_state(state)
    assert not np.array_equal(act_all(c, observations[30:], stims[30:]), original)


def test_act_from_equals_the_step_from_that_state_and_changes_nothing():
    mdp = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 16, 1, "bryan")
    rng = np.random.default_rng(1)
    obs = mdp.reset(2)
    for _ in range(40):
        stim = rng.uniform(-6, 6, 16)
        state, envelope = mdp.get_brain_state(), mdp.get_envelope_state()
        predicted = mdp.brain_act_from(state, obs, stim)
        np.testing.assert_array_equal(mdp.get_brain_state(), state)
        np.testing.assert_array_equal(mdp.get_envelope_state(), envelope)
        obs, *_, info = mdp.step(stim)
        np.testing.assert_array_equal(predicted, info["world_action"])
    # from a past state: what the brain would have done then, while it stays where it is now
    past = state
    now = mdp.get_brain_state()
    answer = mdp.brain_act_from(past, obs, np.zeros(16))
    np.testing.assert_array_equal(mdp.get_brain_state(), now)
    mdp.set_brain_state(past)
    np.testing.assert_array_equal(mdp.step(np.zeros(16))[4]["world_action"], answer)
    # non-finite stimulation passes the envelope, as in a step: no stimulation
    np.testing.assert_array_equal(
        mdp.brain_act_from(now, obs, np.full(16, np.nan)), mdp.brain_act_from(now, obs, np.zeros(16))
    )


def test_stateless_mlp_brains_and_the_gymnasium_env():
    mdp = make_coprocessor_mdp("Pendulum-v1", "mlp", 0.5, 2, 0)
    assert mdp.brain_state_size == 0 and mdp.get_brain_state().shape == (0,)
    obs = mdp.reset(0)
    action = mdp.brain_act_from(np.zeros(0), obs, np.array([1.0, -2.0]))
    np.testing.assert_array_equal(mdp.step(np.array([1.0, -2.0]))[4]["world_action"], action)
    with pytest.raises(ValueError, match="0 entries \\(the brain is stateless\\), got 3"):
        mdp.set_brain_state(np.zeros(3))
    lunar = make_coprocessor_mdp("LunarLander-v2", "mlp", 0.5, 2, 0)  # a Python task: the same API
    assert lunar.brain_state_size == 0 and lunar.get_envelope_state().shape == (3,)
    env = coprocessor_env(ELBOW, brain="mrnn", lesion=0.5, stim_dim=2, seed=1)
    obs, _ = env.reset(seed=0)
    state = env.get_brain_state()
    expected = env.brain_act_from(state, obs, np.array([5.0, 0.0]))
    np.testing.assert_array_equal(env.step(np.array([5.0, 0.0]))[4]["world_action"], expected)
    env.set_brain_state(state)
    np.testing.assert_array_equal(env.get_brain_state(), state)


def test_bad_states_raise_clear_errors_and_change_nothing():
    mdp = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 16, 1, "bryan")
    obs = mdp.reset(0)
    for _ in range(5):
        obs = mdp.step(np.ones(16))[0]
    good = mdp.get_brain_state()
    silenced = int(np.nonzero(mdp.brain_state()["unit_mask"] == 0)[0][0])

    def rejected(state, match):
        with pytest.raises(ValueError, match=match):
            mdp.set_brain_state(state)
        np.testing.assert_array_equal(mdp.get_brain_state(), good)
        with pytest.raises(ValueError, match=match):
            mdp.brain_act_from(state, obs, np.zeros(16))

    rejected(good[:-1], r"700 entries \(x: 300, r: 300, electrode buffer: 100\), got 699")
    rejected(good[None, :], "1-D")
    bad = good.copy()
    bad[3] = np.nan
    rejected(bad, r"x\[3\] should be finite")
    bad = good.copy()
    bad[300 + 5] = 2.0
    rejected(bad, r"r\[5\] should be in \[0, 1\]")
    bad = good.copy()
    bad[silenced] = 0.5
    rejected(bad, "silenced")
    bad = good.copy()
    bad[650] = np.inf
    rejected(bad, r"electrode buffer\[50\] should be finite")
    with pytest.raises(ValueError, match="obs.size should be 9, got 8"):
        mdp.brain_act_from(good, obs[:8], np.zeros(16))
    with pytest.raises(ValueError, match="obs should be finite"):
        mdp.brain_act_from(good, np.full(9, np.nan), np.zeros(16))
    with pytest.raises(ValueError, match="stimulation.size should be 16, got 2"):
        mdp.brain_act_from(good, obs, np.zeros(2))
    with pytest.raises(ValueError, match=r"17 entries \(previous stimulation: 16, charge used: 1\)"):
        mdp.set_envelope_state(np.zeros(3))
    with pytest.raises(ValueError, match="previous stimulation\\[0\\] should be finite with \\|c\\| <= 5"):
        mdp.set_envelope_state(np.r_[9.0, np.zeros(16)])
