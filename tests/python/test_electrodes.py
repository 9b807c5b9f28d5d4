"""Electrode layouts and placements of the modular RNN brain: presets as before, placements chosen
after the injury, recorded activity, the runner's warning, and bad input."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import copac_cpp
from copac_cpp import electrodes
from copac_cpp.coprocessor import injured_mrnn, make_coprocessor_mdp, place_electrodes
from copac_cpp.experiments import run

ELBOW, HAND = "myoElbowPose1D6MRandom-v0", "myoHandReachFixed-v0"
DATA = Path(__file__).parent / "data"


def episode_actions(mdp, stim_dim, seed):
    """The world actions of one episode under seeded random stimulation (the protocol the fixture
    was recorded with, before electrode layouts were data)."""
    rng = np.random.default_rng(seed)
    mdp.reset(7 + seed)
    actions = []
    for _ in range(100):
        *_, terminated, truncated, info = mdp.step(rng.uniform(-5, 5, stim_dim))
        actions.append(info["world_action"])
        if terminated or truncated:
            break
    return np.array(actions)


@pytest.mark.parametrize("preset,stim_dim", [("icml", 2), ("bryan", 16)])
def test_presets_act_as_the_electrodes_before_layouts(preset, stim_dim):
    # first recorded with the implementation before layouts were data (ElectrodeSettings only);
    # re-recorded from the preset path when the packaged elbow brain was replaced (the brain of
    # docs/results-mrnn.md's reproduced chain). On the machine that recorded them the actions are
    # bit for bit equal; the tolerance allows other CPUs' rounding
    recorded = np.load(DATA / "mrnn_preset_actions.npz")[f"{preset}_seed1"]
    by_name = episode_actions(make_coprocessor_mdp(ELBOW, "mrnn", 0.5, stim_dim, 1, preset), stim_dim, 1)
    np.testing.assert_allclose(by_name, recorded, rtol=0, atol=1e-5)
    # the settings path and the layout path are one computation
    rnn = injured_mrnn(ELBOW, 0.5, 1)
    root = str(copac_cpp.assets.model_root())
    envelope = copac_cpp.EnvelopeSettings()
    old = copac_cpp.CoprocessorMdp.with_mrnn_brain(
        ELBOW, root, rnn, copac_cpp.ElectrodeSettings.preset(preset, stim_dim), envelope
    )
    np.testing.assert_array_equal(episode_actions(old, stim_dim, 1), by_name)


def test_layouts_from_centres_unit_lists_and_weights():
    g = copac_cpp.ElectrodeLayout.gaussian(100, [10.0, 60.0], 2.0, gain=1.5, decay=0.5)
    assert (g.count, g.units, g.gain, g.decay) == (2, 100, 1.5, 0.5)
    assert np.argmax(g.weights[:, 0]) == 10 and np.argmax(g.weights[:, 1]) == 60
    np.testing.assert_allclose(g.weights.sum(axis=0), 1.0, rtol=1e-6)
    u = copac_cpp.ElectrodeLayout.from_units(100, [[5], [20, 21]])
    assert u.weights[5, 0] == 1.0 and u.weights[20, 1] == u.weights[21, 1] == 0.5
    w = copac_cpp.ElectrodeLayout(np.array([[1.0], [3.0], [0.0]]))
    np.testing.assert_allclose(w.weights[:, 0], [0.25, 0.75, 0.0])
    preset = copac_cpp.ElectrodeLayout.preset("icml", 2)
    assert np.argmax(preset.weights[:, 0]) == 33 and np.argmax(preset.weights[:, 1]) == 67


def test_perilesional_placement_is_seeded_and_centred_on_surviving_units():
    mask = injured_mrnn(ELBOW, 0.5, 2).unit_mask
    a = place_electrodes(ELBOW, "perilesional", 0.5, 16, 2)
    b = place_electrodes(ELBOW, "perilesional", 0.5, 16, 2)
    c = place_electrodes(ELBOW, "perilesional", 0.5, 16, 3)
    np.testing.assert_array_equal(a.layout.weights, b.layout.weights)
    assert a.probe_steps == 0 and (a.layout.gain, a.layout.decay) == (1.0, electrodes.BRYAN_DECAY)
    assert not np.array_equal(a.layout.weights, c.layout.weights)  # another seed, another injury
    centres = np.argmax(a.layout.weights, axis=0)
    assert np.all(mask[centres] == 1)  # every electrode centred on a living unit
    assert np.all(np.diff(centres) > 0)  # spread along the surviving units, in line order
    alive = np.nonzero(mask[:100])[0]
    assert centres[0] <= alive[len(alive) // 16] and centres[-1] >= alive[-(len(alive) // 16) - 1]
    # more of each electrode on living cortex than the bryan preset's, on average
    bryan = place_electrodes(ELBOW, "bryan", 0.5, 16, 2)
    assert (
        electrodes.living_fraction(a.layout.weights, mask).mean()
        > electrodes.living_fraction(bryan.layout.weights, mask).mean()
    )
    with pytest.raises(ValueError, match="at least 60 surviving M1 units; 50 survive"):
        electrodes.perilesional_layout(mask, 60, 0)


def test_probe_placement_is_seeded_and_counts_its_patient_steps():
    rnn = injured_mrnn(ELBOW, 0.5, 1)
    root = str(copac_cpp.assets.model_root())
    steps = []

    class Counting:
        """An M-bar that counts its steps: the probe must report all of them."""

        def __init__(self, layout):
            self.mdp = copac_cpp.CoprocessorMdp.with_mrnn_brain(ELBOW, root, rnn, layout, copac_cpp.EnvelopeSettings())
            steps.append(0)

        def reset(self, seed):
            return self.mdp.reset(seed)

        def step(self, stim):
            steps[-1] += 1
            return self.mdp.step(stim)

    options = dict(candidates=12, repeats=2, warmup=10)
    a = electrodes.probe_layout(Counting, 4, 7, 5.0, first_episode_seed=50, **options)
    b = electrodes.probe_layout(Counting, 4, 7, 5.0, first_episode_seed=50, **options)
    c = electrodes.probe_layout(Counting, 4, 8, 5.0, first_episode_seed=50, **options)
    assert a.probe_steps == steps[0] == 10 + 24 * 3 - 2  # warm-up, 24 pulses 3 steps apart, up to the last
    np.testing.assert_array_equal(a.layout.weights, b.layout.weights)
    assert a.details["responses"] == b.details["responses"] and a.probe_steps == b.probe_steps
    assert c.details["responses"] != a.details["responses"]
    assert a.layout.count == 4 and (a.layout.gain, a.layout.decay) == (1.0, electrodes.BRYAN_DECAY)
    # the chosen sites are the candidates with the largest responses
    responses = np.array(a.details["responses"])
    assert sorted(a.details["chosen"]) == sorted(np.argsort(-responses)[:4].tolist())
    assert np.all(responses > 0)
    # through make_coprocessor_mdp: the placement rides on the M-bar
    mdp = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 4, 1, "probe")
    assert mdp.placement.name == "probe" and mdp.placement.probe_steps > 0 and mdp.stim_dim == 4


def test_probe_finds_sites_that_move_the_injured_brain():
    """The probe's sites move the action more than the candidates do on average, measured with
    the true brain (one step from its states along an unstimulated episode)."""

    def one_step_effect(mdp, stim_dim):
        obs, effect = mdp.reset(1_000_000), np.zeros(stim_dim)
        for _ in range(60):
            state = mdp.get_brain_state()
            base = mdp.brain_act_from(state, obs, np.zeros(stim_dim))
            for k in range(stim_dim):
                effect[k] += np.abs(mdp.brain_act_from(state, obs, np.eye(stim_dim)[k]) - base).mean()
            obs = mdp.step(np.zeros(stim_dim))[0]
        return effect / 60

    probe = place_electrodes(ELBOW, "probe", 0.5, 8, 1, candidates=24, repeats=2)
    everything = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 24, 1, electrodes.probe_candidates(24))
    chosen = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 8, 1, probe)
    assert one_step_effect(chosen, 8).mean() > 1.2 * one_step_effect(everything, 24).mean()


def test_recorded_activity_is_the_weighted_m1_rates_at_the_sites():
    mdp = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 16, 2, "bryan")
    weights = mdp.brain_state()["electrode_weights"]
    mdp.reset(4)
    rng = np.random.default_rng(0)
    for _ in range(30):
        mdp.step(rng.uniform(-5, 5, 16))
        state = mdp.brain_state()
        recorded = mdp.recorded_activity()
        np.testing.assert_allclose(recorded, weights.T.astype(np.float64) @ state["rates"][:100], rtol=1e-6, atol=1e-9)
        np.testing.assert_array_equal(recorded, state["recorded_activity"])
    assert recorded.max() > 0.01  # real activity
    # one-unit electrodes record exactly the rate of their unit
    single = make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 2, 2, copac_cpp.ElectrodeLayout.from_units(100, [[4], [90]]))
    single.reset(4)
    for _ in range(10):
        single.step(np.array([1.0, -1.0]))
        rates = single.brain_state()["rates"]
        np.testing.assert_array_equal(single.recorded_activity(), rates[[4, 90]].astype(np.float64))
    with pytest.raises(ValueError, match="modular RNN"):
        make_coprocessor_mdp("Pendulum-v1", "mlp", 0.5, 2, 0).recorded_activity()


@pytest.mark.parametrize("task", [ELBOW, HAND])
@pytest.mark.parametrize("seed,expected", [(0, [0, 1]), (1, [1]), (2, [1])])
def test_warning_lists_exactly_the_electrodes_on_silenced_units(task, seed, expected):
    # lesion 0.5, icml: seed 0 silences units 33 and 67, seeds 1 and 2 only 67
    mdp = make_coprocessor_mdp(task, "mrnn", 0.5, 2, seed, "icml")
    mask = mdp.brain_state()["unit_mask"]
    assert [int(mask[33]), int(mask[67])] == [0 if 0 in expected else 1, 0]
    with pytest.warns(UserWarning, match=rf"electrodes \[{', '.join(map(str, expected))}\] drive only silenced"):
        assert run.warn_if_stimulation_cannot_act(mdp) == expected
    # what the warning says is what the brain does: a listed electrode moves nothing
    obs = mdp.reset(1)
    for _ in range(20):
        obs = mdp.step(np.zeros(2))[0]
    state = mdp.get_brain_state()
    base = mdp.brain_act_from(state, obs, np.zeros(2))
    for k in range(2):
        change = np.abs(mdp.brain_act_from(state, obs, 5.0 * np.eye(2)[k]) - base).max()
        assert (change < 1e-6) if k in expected else (change > 1e-4), (k, change)


def test_no_warning_when_every_electrode_reaches_living_units():
    for placement in ("bryan", "perilesional"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert run.warn_if_stimulation_cannot_act(make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 16, 0, placement)) == []


def test_bad_electrodes_raise_clear_errors(capsys):
    with pytest.raises(ValueError, match="known placements: icml, bryan, perilesional, probe"):
        make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 2, 0, "everywhere")
    with pytest.raises(ValueError, match="16 electrodes; stim_dim is 2"):
        make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 2, 0, "bryan")
    with pytest.raises(ValueError, match="stim_dim should be the electrode layout's count, 3, got 2"):
        make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 2, 0, copac_cpp.ElectrodeLayout.from_units(100, [[1], [2], [3]]))
    with pytest.raises(ValueError, match="covers 50 units, M1 has 100"):
        make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 1, 0, copac_cpp.ElectrodeLayout.from_units(50, [[1]]))
    with pytest.raises(ValueError, match="should be finite and >= 0"):
        copac_cpp.ElectrodeLayout(np.array([[1.0, np.nan], [0.0, 1.0]]))
    with pytest.raises(ValueError, match="no weight on any unit"):
        copac_cpp.ElectrodeLayout(np.zeros((4, 1)))
    with pytest.raises(ValueError, match="decay should be in"):
        copac_cpp.ElectrodeLayout.gaussian(100, [3.0], 1.0, decay=0.0)
    with pytest.raises(ValueError, match="centre should be in"):
        copac_cpp.ElectrodeLayout.gaussian(100, [150.0], 1.0)
    with pytest.raises(ValueError, match="unit should be in"):
        copac_cpp.ElectrodeLayout.from_units(100, [[100]])
    with pytest.raises(ValueError, match="electrodes should be a placement name"):
        make_coprocessor_mdp(ELBOW, "mrnn", 0.5, 2, 0, 42)
    with pytest.raises(ValueError, match="takes no options"):
        place_electrodes(ELBOW, "icml", 0.5, 2, 0, sigma=3.0)
    with pytest.raises(SystemExit):  # argparse names the choices
        run.parse_args(["--task", ELBOW, "--electrodes", "everywhere", "--out", "x"])
    assert "perilesional" in capsys.readouterr().err
