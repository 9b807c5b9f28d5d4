"""MyoSuite parity of the observation and reward formulas from identical states.

MyoSuite 2.1.5 itself needs gym 0.13, dm_control 1.0.14 and mujoco 2.3.7, too heavy for the
test environment, so the peer here is MyoSuite's step written out in Python on the ``mujoco``
package (2.3.3) from the same model files, following MyoSuite's source: muscle ctrl =
sigmoid(5 (a - 0.5)), 10 x mj_step then mj_forward, obs = [qpos, qvel * dt, ..., act],
dense reward and done as registered. Both sides start from the same qpos, qvel, muscle
activation and target. Tolerance: 1e-9 absolute (MuJoCo 2.2.2 vs 2.3.3).
"""

import numpy as np
import pytest

import copac_cpp
from copac_cpp import assets

mujoco = pytest.importorskip("mujoco")

TOL = 1e-9
TIPS = ("THtip", "IFtip", "MFtip", "RFtip", "LFtip")


class MyoSuitePeer:
    """MyoSuite's step on the mujoco Python package."""

    def __init__(self, xml):
        self.model = mujoco.MjModel.from_xml_path(str(assets.model_root() / "myosuite" / xml))
        self.data = mujoco.MjData(self.model)
        self.dt = self.model.opt.timestep * 10

    def set(self, qpos, qvel, act):
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:], self.data.qvel[:], self.data.act[:] = qpos, qvel, act
        mujoco.mj_forward(self.model, self.data)

    def physics(self, action):
        muscle = self.model.actuator_dyntype == mujoco.mjtDyn.mjDYN_MUSCLE
        self.data.ctrl[:] = np.where(muscle, 1.0 / (1.0 + np.exp(-5.0 * (action - 0.5))), action)
        for _ in range(10):
            mujoco.mj_step(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)

    def joints(self):
        return [self.data.qpos.copy(), self.data.qvel * self.dt]


class ElbowPeer(MyoSuitePeer):
    def __init__(self):
        super().__init__("envs/myo/assets/elbow/myoelbow_1dof6muscles.xml")

    def obs(self, target):
        return np.concatenate(self.joints() + [target - self.data.qpos, self.data.act])

    def step(self, action, target):
        self.physics(action)
        d = np.linalg.norm(target - self.data.qpos)
        act_mag = np.linalg.norm(self.data.act) / self.model.na
        far = d > 2 * np.pi
        reward = -d + 4.0 * (1.0 * (d < 0.175) + 1.0 * (d < 0.2625)) - act_mag - 50.0 * far
        return self.obs(target), reward, bool(far)


class HandPeer(MyoSuitePeer):
    def __init__(self):
        super().__init__("envs/myo/assets/hand/myohand_pose.xml")
        self.tips = [self.model.site(name).id for name in TIPS]

    def obs(self, target):
        tip = np.concatenate([self.data.site_xpos[i] for i in self.tips])
        return np.concatenate(self.joints() + [tip, target - tip, self.data.act])

    def step(self, action, target):
        self.physics(action)
        obs = self.obs(target)
        d = np.linalg.norm(obs[61:76])
        far_th = 0.22 if self.data.time > 2 * self.dt else np.inf
        reward = -d + 4.0 * (1.0 * (d < 0.125) + 1.0 * (d < 0.0625)) - 50.0 * (d > far_th)
        return obs, reward, bool(d > far_th)


@pytest.mark.parametrize(
    "task_id,peer_type",
    [
        ("myoElbowPose1D6MRandom-v0", ElbowPeer),
        ("myoHandReachFixed-v0", HandPeer),
    ],
)
def test_single_step_parity_from_identical_states(task_id, peer_type):
    ours, peer = copac_cpp.make_task(task_id), peer_type()
    rng = np.random.default_rng(0)
    worst_obs = worst_rew = 0.0
    for episode in range(10):
        ours.reset(episode)
        target = np.asarray(ours.target)
        for t in range(20):
            # a state reached by random muscle commands, copied to the peer
            qpos, qvel = ours.get_state()
            act = np.asarray(ours.activation)
            peer.set(qpos, qvel, act)
            peer.data.time = ours.elapsed_steps * peer.dt
            np.testing.assert_allclose(ours.set_state(qpos, qvel), peer.obs(target), atol=TOL, rtol=0)
            action = rng.uniform(-1, 1, size=ours.act_dim)
            obs_o, rew_o, term_o, _, _ = ours.step(action)
            obs_p, rew_p, term_p = peer.step(action, target)
            worst_obs = max(worst_obs, float(np.max(np.abs(obs_o - obs_p))))
            worst_rew = max(worst_rew, abs(rew_o - rew_p))
            assert term_o == term_p
            if term_o:
                break
    assert worst_obs <= TOL and worst_rew <= TOL, (worst_obs, worst_rew)


def test_elbow_from_a_chosen_state():
    """Start angle 0.5, target 1.0, zero action: values of MyoSuite's step replayed on 2.3.3."""
    task = copac_cpp.make_task("myoElbowPose1D6MRandom-v0")
    task.reset(0)
    task.set_state(np.array([0.5]), np.array([0.0]))
    task.set_activation(np.zeros(6))
    obs = task.set_target(np.array([1.0]))
    assert obs[2] == pytest.approx(0.5)
    qpos, rewards = [], []
    for _ in range(3):
        obs, reward, *_ = task.step(np.zeros(6))
        qpos.append(obs[0])
        rewards.append(reward)
    np.testing.assert_allclose(qpos, [0.5011205649, 0.5045091666, 0.5098076902], atol=1e-9)
    np.testing.assert_allclose(rewards, [-0.5293948082, -0.5264510448, -0.5211611122], atol=1e-9)


def test_hand_first_steps_and_far_rule():
    """The hand from its fixed start, zero action; the far rule is off on the first step only."""
    task = copac_cpp.make_task("myoHandReachFixed-v0")
    obs = task.reset(0)
    assert np.linalg.norm(obs[61:76]) == pytest.approx(0.1966291752, abs=1e-9)
    dists = []
    for _ in range(3):
        obs, reward, terminated, *_ = task.step(np.zeros(39))
        dists.append(np.linalg.norm(obs[61:76]))
        assert reward == pytest.approx(-dists[-1]) and not terminated
    np.testing.assert_allclose(dists, [0.1889643499, 0.1741695509, 0.1590658833], atol=1e-9)
    # move the targets 0.3 away: the first step is exempt, the second terminates with -50
    task.reset(0)
    task.set_target(np.asarray(task.target) + 0.3 / np.sqrt(15))
    _, r1, t1, *_ = task.step(np.zeros(39))
    _, r2, t2, *_ = task.step(np.zeros(39))
    assert not t1 and r1 > -1
    assert t2 and r2 < -50


def test_target_and_activation_validation():
    task = copac_cpp.make_task("myoHandReachFixed-v0")
    task.reset(0)
    with pytest.raises(ValueError, match="target.size should be 15"):
        task.set_target(np.zeros(3))
    with pytest.raises(ValueError, match="act.size should be 39"):
        task.set_activation(np.zeros(6))
    with pytest.raises(ValueError, match="not finite"):
        task.set_activation(np.full(39, np.nan))


def _peer_rwd_dict(task_id, peer, target):
    """MyoSuite's get_reward_dict (pose_v0 / reach_v0) on the peer's state after its step."""
    obs = peer.obs(target)
    if task_id == "myoElbowPose1D6MRandom-v0":
        d = np.linalg.norm(target - peer.data.qpos)
        far = d > 2 * np.pi
        terms = dict(
            pose=-d,
            bonus=1.0 * (d < 0.175) + 1.0 * (d < 1.5 * 0.175),
            penalty=-1.0 * far,
            act_reg=-np.linalg.norm(peer.data.act) / peer.model.na,
            sparse=-d,
            solved=d < 0.175,
            done=far,
        )
        weights = dict(pose=1.0, bonus=4.0, penalty=50.0, act_reg=1.0)
    else:
        d = np.linalg.norm(obs[61:76])
        far = d > (0.22 if peer.data.time > 2 * peer.dt else np.inf)
        terms = dict(
            reach=-d,
            bonus=1.0 * (d < 2 * 0.0625) + 1.0 * (d < 0.0625),
            penalty=-1.0 * far,
            sparse=-d,
            solved=d < 0.0625,
            done=far,
        )
        weights = dict(reach=1.0, bonus=4.0, penalty=50.0)
    terms["dense"] = sum(w * terms[k] for k, w in weights.items())
    return terms


@pytest.mark.parametrize(
    "task_id,peer_type",
    [
        ("myoElbowPose1D6MRandom-v0", ElbowPeer),
        ("myoHandReachFixed-v0", HandPeer),
    ],
)
def test_step_info_has_myosuite_terms(task_id, peer_type):
    """info: MyoSuite's env_info keys (rwd_dict, rwd_dense, rwd_sparse, solved, done, time) with the
    values of its reward dict, from identical states."""
    ours, peer = copac_cpp.make_task(task_id), peer_type()
    rng = np.random.default_rng(1)
    for episode in range(4):
        ours.reset(episode)
        target = np.asarray(ours.target)
        for _ in range(10):
            qpos, qvel = ours.get_state()
            peer.set(qpos, qvel, np.asarray(ours.activation))
            peer.data.time = ours.elapsed_steps * peer.dt
            ours.set_state(qpos, qvel)
            action = rng.uniform(-1, 1, size=ours.act_dim)
            _, reward, terminated, _, info = ours.step(action)
            peer.step(action, target)
            expected = _peer_rwd_dict(task_id, peer, target)
            assert sorted(info["rwd_dict"]) == sorted(expected)
            for key, value in expected.items():
                assert abs(float(info["rwd_dict"][key]) - float(value)) <= TOL, (key, info["rwd_dict"][key], value)
            assert info["solved"] is bool(expected["solved"]) and info["done"] is bool(expected["done"]) is terminated
            assert abs(info["rwd_dense"] - reward) <= 1e-12 and info["rwd_sparse"] == info["rwd_dict"]["sparse"]
            assert abs(info["time"] - peer.data.time) <= 1e-12
            if terminated:
                break
