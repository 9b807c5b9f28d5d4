#include "brain/mrnn_brain.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/stimulated_brain.h"
#include "support/alloc_counter.h"

namespace copac::brain {
namespace {

constexpr int kObs = 4, kAct = 3, kN = 20;  // 20 units per module: 60 in all

ModularRnn Injured() {
  ModularRnnSettings s;
  s.units_per_module = kN;
  s.inter_density = 0.3;
  s.head_hidden = {16};
  s.seed = 5;
  ModularRnn rnn(kObs, kAct, s);
  rnn.SilenceFraction(Module::kM1, 0.5, 2);
  return rnn;
}

// bryan-like electrodes (decay 0.3): the buffer carries current from step to step
MrnnBrain MakeBrain() {
  return MrnnBrain(Injured(), std::vector<double>(kAct, 0.0), std::vector<double>(kAct, 1.0),
                   GaussianLayout(kN, {3.0, 9.5, 16.0}, 2.0, 1.0, 0.3));
}

struct Inputs {
  std::vector<double> obs, stim;
};

// T steps of random observations and stimulations
std::vector<Inputs> RandomInputs(int steps, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Inputs> in(steps);
  for (auto& s : in) {
    for (int i = 0; i < kObs; ++i) s.obs.push_back(u(rng));
    for (int k = 0; k < 3; ++k) s.stim.push_back(5 * u(rng));
  }
  return in;
}

std::vector<double> RunSteps(Brain& b, const std::vector<Inputs>& in) {
  std::vector<double> actions;
  double a[kAct];
  for (const auto& s : in) {
    b.Act(s.obs.data(), s.stim.data(), a);
    actions.insert(actions.end(), a, a + kAct);
  }
  return actions;
}

std::vector<double> Saved(const Brain& b) {
  std::vector<double> state(b.state_size());
  b.SaveState(state.data());
  return state;
}

TEST(MrnnBrainState, CloneRoundTripGivesIdenticalSteps) {
  MrnnBrain a = MakeBrain();
  EXPECT_EQ(a.state_size(), 2 * 3 * kN + kN);
  a.Reset(0);
  RunSteps(a, RandomInputs(30, 1));
  const std::vector<double> state = Saved(a);
  ASSERT_GT(a.electrodes().buffer().squaredNorm(), 0.0f);  // the buffer is part of what is cloned
  const std::vector<Inputs> next = RandomInputs(40, 2);
  const std::vector<double> original = RunSteps(a, next);

  // back in time on the same brain
  a.RestoreState(state.data());
  EXPECT_EQ(Saved(a), state);
  EXPECT_EQ(RunSteps(a, next), original);
  // into a fresh copy that lived another life
  MrnnBrain b = MakeBrain();
  b.Reset(0);
  RunSteps(b, RandomInputs(7, 3));
  b.RestoreState(state.data());
  EXPECT_EQ(RunSteps(b, next), original);
  // without the buffer the steps differ: the buffer is state
  std::vector<double> no_buffer = state;
  for (int i = 2 * 3 * kN; i < a.state_size(); ++i) no_buffer[i] = 0.0;
  b.RestoreState(no_buffer.data());
  EXPECT_NE(RunSteps(b, next), original);
}

TEST(MrnnBrainState, ActFromEqualsActFromThatStateAndChangesNothing) {
  MrnnBrain brain = MakeBrain();
  brain.Reset(0);
  const std::vector<Inputs> in = RandomInputs(25, 4);
  RunSteps(brain, in);
  const std::vector<double> state = Saved(brain);
  // a different present: the brain moves on, ActFrom still answers for `state`
  RunSteps(brain, RandomInputs(5, 5));
  const std::vector<double> now = Saved(brain);
  double from[kAct], act[kAct];
  {
    testing::AllocationCounter counter;
    brain.ActFrom(state.data(), in[3].obs.data(), in[3].stim.data(), from);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_EQ(Saved(brain), now);
  brain.RestoreState(state.data());
  brain.Act(in[3].obs.data(), in[3].stim.data(), act);
  for (int j = 0; j < kAct; ++j) EXPECT_EQ(from[j], act[j]);
}

TEST(MrnnBrainState, SaveAndRestoreDoNotAllocate) {
  MrnnBrain brain = MakeBrain();
  brain.Reset(0);
  RunSteps(brain, RandomInputs(5, 6));
  std::vector<double> state(brain.state_size());
  testing::AllocationCounter counter;
  brain.SaveState(state.data());
  brain.RestoreState(state.data());
  EXPECT_EQ(counter.count(), 0u);
}

TEST(MrnnBrainState, RejectsImpossibleStatesAndStaysAsItWas) {
  MrnnBrain brain = MakeBrain();
  brain.Reset(0);
  RunSteps(brain, RandomInputs(10, 7));
  const std::vector<double> good = Saved(brain);
  int silenced = -1, alive = -1;
  for (int i = 0; i < kN; ++i) (brain.rnn().unit_mask()[i] == 0.0f ? silenced : alive) = i;
  ASSERT_GE(silenced, 0);
  ASSERT_GE(alive, 0);
  const int units = 3 * kN;
  auto expect_reject = [&](int index, double value, const char* says) {
    std::vector<double> bad = good;
    bad[index] = value;
    try {
      brain.RestoreState(bad.data());
      ADD_FAILURE() << "accepted entry " << index << " = " << value;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
    EXPECT_THROW(brain.CheckState(bad.data()), std::invalid_argument);
    EXPECT_EQ(Saved(brain), good);
  };
  expect_reject(alive, std::numeric_limits<double>::quiet_NaN(), "finite");
  expect_reject(units + alive, 1.5, "[0, 1]");
  expect_reject(units + alive, -0.1, "[0, 1]");
  expect_reject(silenced, 0.3, "silenced");
  expect_reject(units + silenced, 0.3, "silenced");
  expect_reject(2 * units + 1, std::numeric_limits<double>::infinity(), "electrode buffer");
  brain.CheckState(good.data());
}

TEST(MrnnBrain, RecordedActivityIsTheWeightedM1Rates) {
  // one-unit electrodes record exactly that unit's rate
  MrnnBrain single(Injured(), std::vector<double>(kAct, 0.0), std::vector<double>(kAct, 1.0),
                   UnitListLayout(kN, {{0}, {7}, {13}}, 1.0, 1.0));
  MrnnBrain gaussian = MakeBrain();
  single.Reset(0);
  gaussian.Reset(0);
  const std::vector<Inputs> in = RandomInputs(20, 8);
  double a[kAct], rec[3];
  bool some_active = false;
  for (const auto& s : in) {
    single.Act(s.obs.data(), s.stim.data(), a);
    single.RecordedActivity(rec);
    EXPECT_EQ(rec[0], single.rates()[0]);
    EXPECT_EQ(rec[1], single.rates()[7]);
    EXPECT_EQ(rec[2], single.rates()[13]);
    gaussian.Act(s.obs.data(), s.stim.data(), a);
    gaussian.RecordedActivity(rec);
    const Eigen::VectorXd expected =
        gaussian.electrodes().weights().cast<double>().transpose() * gaussian.rates().head(kN).cast<double>();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rec[k], expected[k], 1e-12);
    some_active |= expected.maxCoeff() > 0.01;
  }
  EXPECT_TRUE(some_active);  // the test sees real activity, not zeros
}

TEST(MrnnBrain, RejectsALayoutForAnotherLine) {
  EXPECT_THROW(MrnnBrain(Injured(), std::vector<double>(kAct, 0.0), std::vector<double>(kAct, 1.0),
                         GaussianLayout(kN + 1, {3.0}, 1.0, 1.0, 1.0)),
               std::invalid_argument);
}

TEST(MlpBrainState, IsStatelessAndActFromIsAct) {
  nn::Mlp actor(nn::MlpSettings{{3, 32, 32, 2}});
  std::mt19937_64 rng(0);
  actor.InitUniform(rng);
  MlpBrain brain(actor, {-2.0}, {2.0}, MlpBrainSettings{0.5, 1, 2, 1});
  EXPECT_EQ(brain.state_size(), 0);
  const double obs[3] = {0.2, -0.4, 1.0}, stim[2] = {1.0, -3.0};
  double a, b;
  brain.Act(obs, stim, &a);
  brain.ActFrom(nullptr, obs, stim, &b);
  EXPECT_EQ(a, b);
}

TEST(StimulatedBrainState, ActFromPreviewsTheEnvelopeWithoutAdvancingIt) {
  // a slew limit makes the envelope's output depend on its state
  StimulatedBrain sb(std::make_unique<MrnnBrain>(MakeBrain()), safety::EnvelopeSettings{5.0, 1.0, 0.0});
  sb.Reset(0);
  const std::vector<Inputs> in = RandomInputs(10, 9);
  double applied[3], action[kAct];
  for (const auto& s : in) sb.Act(s.obs.data(), s.stim.data(), applied, action);
  const std::vector<double> state = Saved(sb.brain());
  std::vector<double> envelope(sb.envelope().state_size());
  sb.envelope().SaveState(envelope.data());
  const double stim[3] = {5.0, -5.0, 0.5};
  double from_applied[3], from_action[kAct];
  {
    testing::AllocationCounter counter;
    sb.ActFrom(state.data(), in[0].obs.data(), stim, from_applied, from_action);
    EXPECT_EQ(counter.count(), 0u);
  }
  std::vector<double> envelope_after(sb.envelope().state_size());
  sb.envelope().SaveState(envelope_after.data());
  EXPECT_EQ(envelope_after, envelope);
  EXPECT_EQ(Saved(sb.brain()), state);
  sb.Act(in[0].obs.data(), stim, applied, action);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(from_applied[k], applied[k]);
  for (int j = 0; j < kAct; ++j) EXPECT_EQ(from_action[j], action[j]);
  EXPECT_LE(std::abs(applied[0] - envelope[0]), 1.0 + 1e-12);  // the slew limit acted from the saved state
}

}  // namespace
}  // namespace copac::brain
