// f-hat that also reads the previous world action or the electrodes' recording
// (BrainModelSettings.previous_action, .recorded; docs/spec.md §11.8): the agent tracks them
// through Perceive, M-hat feeds f-hat its own last action.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "brain/brain.h"
#include "copac/copac_agent.h"
#include "copac/online_protocol.h"
#include "nn/binary_io.h"
#include "sim/registry.h"
#include "support/pendulum_brain.h"

namespace copac {
namespace {

// A brain with inertia, as a recurrent one has: its torque follows its own last torque, so the
// observation and the stimulation alone explain little of it.
class LaggedBrain : public test::PendulumShapedBrain {
 public:
  void Reset(uint64_t) override { last_ = 0.0; }
  void Act(const double* obs, const double* stim, double* action) override {
    last_ = 0.9 * last_ + 0.1 * 2.0 * std::tanh(obs[2]) + 0.04 * stim[0];
    action[0] = std::clamp(last_, -2.0, 2.0);
  }

 private:
  double last_ = 0.0;
};

// A brain with a hidden drive that its electrodes record (as a recurrent brain's M1 rates): the
// torque is the drive plus the stimulation's effect.
class RecordedBrain : public LaggedBrain {
 public:
  void Reset(uint64_t seed) override {
    LaggedBrain::Reset(seed);
    drive_ = 0.5;
  }
  void Act(const double* obs, const double* stim, double* action) override {
    action[0] = std::clamp(drive_ + 0.04 * stim[0], -2.0, 2.0);
    drive_ = 0.8 * drive_ + 0.6 * std::sin(3.0 * obs[0] + obs[2]);
  }
  int recorded_size() const override { return 2; }
  void RecordedActivity(double* out) const override {
    out[0] = drive_;
    out[1] = -drive_;
  }

 private:
  double drive_ = 0.5;
};

nn::Mlp Critic(int obs_dim, int act_dim, uint64_t seed) {
  nn::Mlp q(nn::MlpSettings{{obs_dim + act_dim, 16, 1}});
  std::mt19937_64 init(seed);
  q.InitUniform(init);
  return q;
}

std::unique_ptr<CopacAgent> Agent(bool previous_action, bool q_update, bool random_collection, bool recorded = false) {
  CopacSettings s;
  s.q_update = q_update;
  s.random_collection = random_collection;
  s.model.previous_action = previous_action;
  s.model.recorded = recorded;
  const sim::TaskSpec spec = sim::MakeTask("Pendulum-v1", "")->spec();
  return std::make_unique<CopacAgent>(spec, 2, Critic(3, 1, 1), Critic(3, 1, 2),
                                      q_update ? sim::MakeTask("Pendulum-v1", "") : nullptr, safety::EnvelopeSettings{},
                                      s, 5);
}

TEST(PreviousAction, FHatThatReadsItLearnsABrainWithInertia) {
  double loss[2];
  for (bool previous : {false, true}) {
    CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<LaggedBrain>(), safety::EnvelopeSettings{});
    auto agent = Agent(previous, false, true);  // random stimulation, as f-hat's early data
    for (int e = 0; e < 5; ++e) RunEpisode(mdp, *agent, e, true);
    EXPECT_EQ(agent->brain_model().state_dim(), previous ? 4 : 3);
    loss[previous] = agent->counters().last_model_loss;
  }
  // the agent handed f-hat the right previous actions: with them the fit is far better
  EXPECT_LT(loss[1], 0.25 * loss[0]) << "without " << loss[0] << ", with " << loss[1];
}

TEST(Recorded, FHatThatReadsTheRecordingLearnsAHiddenDrive) {
  double loss[2];
  for (bool recorded : {false, true}) {
    CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<RecordedBrain>(), safety::EnvelopeSettings{});
    auto agent = Agent(false, false, true, recorded);
    for (int e = 0; e < 5; ++e) RunEpisode(mdp, *agent, e, true);
    EXPECT_EQ(agent->brain_model().state_dim(), recorded ? 5 : 3);
    loss[recorded] = agent->counters().last_model_loss;
  }
  EXPECT_LT(loss[1], 0.25 * loss[0]) << "without " << loss[0] << ", with " << loss[1];
}

TEST(Recorded, NeedsABrainThatRecords) {
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<LaggedBrain>(), safety::EnvelopeSettings{});
  auto agent = Agent(false, false, true, true);
  EXPECT_THROW(RunEpisode(mdp, *agent, 0, true), std::invalid_argument);  // the MLP-like brain records nothing
}

TEST(Recorded, TheRecordingModelLearnsTheNextRecordingAndMHatRollsIt) {
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<RecordedBrain>(), safety::EnvelopeSettings{});
  auto agent = Agent(false, true, false, true);  // Q calibration after the fourth episode
  for (int e = 0; e < 5; ++e) RunEpisode(mdp, *agent, e, true);
  // the next drive, 0.8 drive + 0.6 sin(3 obs[0] + obs[2]), is a function of what f-hat reads
  // (the recording holds the drive): of mean square 0.76 over five unstimulated episodes, fitted
  // far better than by zero
  const double loss = agent->brain_model().last_recording_loss();
  EXPECT_GT(loss, 0.0);  // fitted
  EXPECT_LT(loss, 0.02);
  EXPECT_GT(agent->counters().calibration_fits, 0);
  EXPECT_GT(agent->counters().model_steps, 0);
  EXPECT_EQ(agent->counters().dropped_nonfinite, 0);
  // the recording model, its data and the reset recording survive a save and restore
  nn::BinaryWriter out;
  agent->SaveState(out);
  auto restored = Agent(false, true, false, true);
  nn::BinaryReader in(out.bytes(), "state");
  restored->LoadState(in);
  nn::BinaryWriter again;
  restored->SaveState(again);
  EXPECT_EQ(again.bytes(), out.bytes());
  RunEpisode(mdp, *agent, 7, true);
  RunEpisode(mdp, *restored, 7, true);
  EXPECT_EQ(agent->critic(0).parameters(), restored->critic(0).parameters());

  // a corrupt state is refused by name, never loaded: the reset recording (the last 2 doubles)
  // not finite, the state cut short
  std::string bad = out.bytes();
  const double nan = std::nan("");
  std::memcpy(&bad[bad.size() - 8], &nan, 8);
  nn::BinaryReader corrupt(bad, "state");
  EXPECT_THROW(Agent(false, true, false, true)->LoadState(corrupt), std::runtime_error);
  nn::BinaryReader cut(out.bytes().substr(0, out.bytes().size() - 12), "state");
  EXPECT_THROW(Agent(false, true, false, true)->LoadState(cut), std::runtime_error);
}

TEST(Recorded, AnObservedStepMustBeFollowedByItsRecording) {
  // without Q calibration nothing would use a recording model, so none is learnt
  EXPECT_THROW(Agent(false, false, false, true)->brain_model().recording_net(), std::logic_error);
  auto agent = Agent(false, true, false, true);
  const double obs[3] = {0.1, 0.9, -2.0}, recorded[2] = {0.5, -0.5}, action[1] = {0.3}, stim[2] = {0.0, 0.0};
  agent->Perceive(Percept{nullptr, recorded, 2, false});
  double c[2];
  agent->Act(obs, true, c);
  agent->Observe(Transition{obs, stim, action, -1.0, obs, false, false});
  EXPECT_THROW(agent->Perceive(Percept{action, nullptr, 0, true}), std::invalid_argument);
  agent->Perceive(Percept{action, recorded, 2, true});
  EXPECT_FALSE(agent->brain_model().awaits_recording());
}

// a recording model r = 2 obs[1] + applied[0], f-hat tanh(0.1 r_prev[0]): M-hat steps both
TEST(Recorded, ModelMdpFeedsFHatThePredictedRecording) {
  const int in = 3 + 2 + 2;  // obs, r_prev, stim
  nn::Mlp f(nn::MlpSettings{{in, 1, 1}, nn::Activation::kIdentity, nn::Activation::kTanh});
  f.parameters().setZero();
  f.weight(0)(0, 3) = 1.0f;
  f.weight(1)(0, 0) = 0.1f;
  nn::Mlp r(nn::MlpSettings{{in, 2}, nn::Activation::kIdentity, nn::Activation::kIdentity});
  r.parameters().setZero();
  r.weight(0)(0, 1) = 2.0f;
  r.weight(0)(0, 5) = 1.0f;
  ModelMdp mhat(sim::MakeTask("Pendulum-v1", ""), f, safety::EnvelopeSettings{}, false, r);
  EXPECT_EQ(mhat.stim_dim(), 2);
  sim::Vec reset(2), obs(3), action(1), applied(2), stim(2);
  reset << 3.0, -1.0;
  mhat.set_reset_recording(reset);
  mhat.Reset(1, obs);
  EXPECT_EQ(mhat.model_state().tail(2), reset);
  stim << 0.5, 0.0;
  const double y = obs[1];
  mhat.Step(stim, obs, action, applied);
  EXPECT_NEAR(action[0], 2.0 * std::tanh(0.3), 1e-5);  // f-hat read the reset recording
  EXPECT_NEAR(mhat.model_state()[3], 2.0 * y + applied[0], 1e-5);
  EXPECT_EQ(mhat.model_state()[4], 0.0);
  nn::BinaryWriter out;
  mhat.SaveState(out);
  ModelMdp copy(sim::MakeTask("Pendulum-v1", ""), f, safety::EnvelopeSettings{}, false, r);
  nn::BinaryReader saved(out.bytes(), "state");
  copy.LoadState(saved);
  EXPECT_EQ(copy.model_state(), mhat.model_state());
  copy.Reset(2, obs);  // the reset recording came with the state
  EXPECT_EQ(copy.model_state().tail(2), reset);

  reset[0] = std::nan("");
  EXPECT_THROW(mhat.set_reset_recording(reset), std::invalid_argument);
  nn::Mlp narrow(nn::MlpSettings{{in, 1}, nn::Activation::kIdentity, nn::Activation::kIdentity});
  EXPECT_THROW(ModelMdp(sim::MakeTask("Pendulum-v1", ""), f, safety::EnvelopeSettings{}, false, narrow),
               std::invalid_argument);
}

TEST(PreviousAction, TheAgentRefusesToDecideTwiceWithoutBeingToldTheAction) {
  auto agent = Agent(true, false, false);
  const double obs[3] = {0.1, 0.9, -2.0}, action[1] = {1.5};
  double c1[2], c2[2];
  EXPECT_THROW(agent->Act(obs, false, c1), std::logic_error);  // not told of the reset
  agent->Perceive(Percept{});
  agent->Act(obs, false, c1);
  EXPECT_THROW(agent->Act(obs, false, c2), std::logic_error);
  agent->Perceive(Percept{action});
  agent->Act(obs, false, c2);  // told: decides again
  const double nan[1] = {std::nan("")};
  EXPECT_THROW(agent->Perceive(Percept{nan}), std::invalid_argument);
  auto plain = Agent(false, false, false);
  plain->Act(obs, false, c1);
  plain->Act(obs, false, c2);  // the paper's f-hat needs nothing
}

TEST(PreviousAction, TheDecisionDependsOnThePreviousAction) {
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<LaggedBrain>(), safety::EnvelopeSettings{});
  auto agent = Agent(true, false, true);
  for (int e = 0; e < 3; ++e) RunEpisode(mdp, *agent, e, true);
  const double obs[3] = {0.1, 0.9, -2.0};
  double c[2][2];
  for (int i = 0; i < 2; ++i) {
    const double previous[1] = {i == 0 ? -1.5 : 1.5};
    agent->Perceive(Percept{previous});
    agent->Act(obs, false, c[i]);
    agent->Perceive(Percept{previous, nullptr, 0, true});  // the episode ends: the next starts from zero
  }
  EXPECT_TRUE(c[0][0] != c[1][0] || c[0][1] != c[1][1]);
}

TEST(PreviousAction, CalibratesOnModelRolloutsAndRestoresItsState) {
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::make_unique<LaggedBrain>(), safety::EnvelopeSettings{});
  auto agent = Agent(true, true, false);
  for (int e = 0; e < 4; ++e) RunEpisode(mdp, *agent, e, true);
  EXPECT_GT(agent->counters().model_steps, 0);
  EXPECT_EQ(agent->counters().dropped_nonfinite, 0);
  nn::BinaryWriter out;
  agent->SaveState(out);
  auto restored = Agent(true, true, false);
  nn::BinaryReader in(out.bytes(), "state");
  restored->LoadState(in);
  nn::BinaryWriter again;
  restored->SaveState(again);
  EXPECT_EQ(again.bytes(), out.bytes());
  auto plain = Agent(false, true, false);  // f-hat of another width
  nn::BinaryReader other(out.bytes(), "state");
  EXPECT_THROW(plain->LoadState(other), std::runtime_error);
}

// f-hat = tanh(0.5 a_prev + 0.3): M-hat must feed it its own last output
nn::Mlp ReadsOnlyThePreviousAction() {
  nn::Mlp f(nn::MlpSettings{{3 + 1 + 2, 1, 1}, nn::Activation::kRelu, nn::Activation::kTanh});
  f.parameters().setZero();
  f.weight(0)(0, 3) = 1.0f;  // hidden = relu(a_prev + 10)
  f.bias(0)[0] = 10.0f;
  f.weight(1)(0, 0) = 0.5f;  // out = tanh(0.5 (hidden - 10) + 0.3)
  f.bias(1)[0] = -5.0f + 0.3f;
  return f;
}

TEST(PreviousAction, ModelMdpFeedsFHatItsOwnLastOutput) {
  ModelMdp mhat(sim::MakeTask("Pendulum-v1", ""), ReadsOnlyThePreviousAction(), safety::EnvelopeSettings{}, true);
  EXPECT_EQ(mhat.stim_dim(), 2);
  sim::Vec obs(3), action(1), applied(2), stim = sim::Vec::Zero(2);
  mhat.Reset(1, obs);
  mhat.Step(stim, obs, action, applied);
  const double u1 = std::tanh(0.3);
  EXPECT_NEAR(action[0], 2.0 * u1, 1e-5);  // Pendulum's box is [-2, 2]
  EXPECT_NEAR(mhat.model_state()[3], u1, 1e-6);
  nn::BinaryWriter out;
  mhat.SaveState(out);
  mhat.Step(stim, obs, action, applied);
  const double second = action[0];
  EXPECT_NEAR(second, 2.0 * std::tanh(0.5 * u1 + 0.3), 1e-5);

  ModelMdp copy(sim::MakeTask("Pendulum-v1", ""), ReadsOnlyThePreviousAction(), safety::EnvelopeSettings{}, true);
  nn::BinaryReader in(out.bytes(), "state");
  copy.LoadState(in);
  copy.Step(stim, obs, action, applied);
  EXPECT_EQ(action[0], second);  // the saved state carries f-hat's last output

  mhat.Reset(2, obs);  // a reset starts from zero again
  mhat.Step(stim, obs, action, applied);
  EXPECT_NEAR(action[0], 2.0 * u1, 1e-5);

  std::string bad = out.bytes();  // the last 8 bytes: the saved previous action
  const double outside = 1.5;
  std::memcpy(&bad[bad.size() - 8], &outside, 8);
  nn::BinaryReader corrupt(bad, "state");
  EXPECT_THROW(copy.LoadState(corrupt), std::runtime_error);
}

}  // namespace
}  // namespace copac
