#include "copac/coprocessor.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "brain/mrnn_brain.h"
#include "sim/registry.h"
#include "support/alloc_counter.h"
#include "support/pendulum_brain.h"

namespace copac {
namespace {

// Records the largest stimulation it ever received, and whether any was not finite.
class SpyBrain : public test::PendulumShapedBrain {
 public:
  void Reset(uint64_t) override {}
  void Act(const double*, const double* stim, double* action) override {
    for (int k = 0; k < 2; ++k) {
      all_finite &= std::isfinite(stim[k]);
      largest = std::max(largest, std::abs(stim[k]));
    }
    action[0] = 0.5 * stim[0];
  }
  double largest = 0.0;
  bool all_finite = true;
};

TEST(CoprocessorMdp, FuzzedStimulationNeverReachesTheBrainOutsideTheEnvelope) {
  auto spy_owner = std::make_unique<SpyBrain>();
  SpyBrain* spy = spy_owner.get();
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::move(spy_owner), safety::EnvelopeSettings{5.0});
  sim::Vec obs(3), stim(2), action(1), applied(2);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), 1e308, -1e308};
  long events = 0;
  uint64_t episode = 0;
  mdp.Reset(episode, obs);
  for (int step = 0; step < 100000; ++step) {
    for (int k = 0; k < 2; ++k) {
      const uint64_t kind = rng() % 4;
      stim[k] = kind == 0 ? specials[rng() % 5] : kind == 1 ? u(rng) * 1e6 : u(rng) * 6.0;
    }
    const CoprocessorStep s = mdp.Step(stim, obs, action, applied);
    events += s.envelope.changed;
    ASSERT_LE(applied.cwiseAbs().maxCoeff(), 5.0);
    if (s.result.truncated || s.result.terminated) mdp.Reset(++episode, obs);
  }
  EXPECT_TRUE(spy->all_finite);
  EXPECT_LE(spy->largest, 5.0);
  EXPECT_GT(events, 50000);
}

TEST(CoprocessorMdp, ReportsTheBrainsWorldActionAndRejectsMismatches) {
  nn::Mlp actor(nn::MlpSettings{{3, 32, 32, 2}});
  std::mt19937_64 rng(0);
  actor.InitUniform(rng);
  auto brain = std::make_unique<brain::MlpBrain>(actor, std::vector<double>{-2.0}, std::vector<double>{2.0},
                                                 brain::MlpBrainSettings{0.5, 1, 2, 1});
  CoprocessorMdp mdp(sim::MakeTask("Pendulum-v1", ""), std::move(brain), safety::EnvelopeSettings{});
  sim::Vec obs(3), stim = sim::Vec::Zero(2), action(1), applied(2), wrong(3);
  EXPECT_THROW(mdp.Step(stim, obs, action, applied), std::logic_error);
  mdp.Reset(3, obs);
  const CoprocessorStep s = mdp.Step(stim, obs, action, applied);
  EXPECT_LE(std::abs(action[0]), 2.0);
  EXPECT_FALSE(s.envelope.changed);
  EXPECT_THROW(mdp.Step(wrong, obs, action, applied), std::invalid_argument);
  // a brain for another task
  auto other = std::make_unique<brain::MlpBrain>(actor, std::vector<double>{-1.0}, std::vector<double>{1.0},
                                                 brain::MlpBrainSettings{});
  EXPECT_THROW(CoprocessorMdp(sim::MakeTask("Swimmer-v4", sim::DefaultModelRoot()), std::move(other),
                              safety::EnvelopeSettings{}),
               std::invalid_argument);
}

TEST(ModelMdp, StepsTheTaskWithTheRescaledModelAction) {
  // f_hat with zero weights and bias atanh(0.5): always 0.5 in [-1, 1], i.e. torque 1 in [-2, 2]
  nn::Mlp model(nn::MlpSettings{{5, 4, 1}, nn::Activation::kRelu, nn::Activation::kTanh});
  model.parameters().setZero();
  model.bias(1)[0] = std::atanh(0.5f);
  ModelMdp mdp(sim::MakeTask("Pendulum-v1", ""), model, safety::EnvelopeSettings{});
  sim::Vec obs(3), stim(2), action(1), applied(2);
  stim << 1.0, -9.0;
  mdp.Reset(0, obs);
  mdp.Step(stim, obs, action, applied);
  EXPECT_NEAR(action[0], 1.0, 1e-6);
  EXPECT_EQ(applied[1], -5.0);
  nn::Mlp wrong(nn::MlpSettings{{5, 4, 1}});  // identity output
  EXPECT_THROW(ModelMdp(sim::MakeTask("Pendulum-v1", ""), wrong, safety::EnvelopeSettings{}), std::invalid_argument);
}

TEST(ModelMdp, ANonFiniteModelActionEndsTheEpisodeWithoutSteppingTheTask) {
  // f-hat's float arithmetic can overflow (absurd weights from a file, a diverged fit); the task
  // refuses a NaN action, so M-hat must stop before it: truncated, the observation unchanged
  nn::Mlp model(nn::MlpSettings{{5, 4, 1}, nn::Activation::kRelu, nn::Activation::kTanh});
  model.parameters().setZero();
  model.bias(1)[0] = std::numeric_limits<float>::quiet_NaN();
  ModelMdp mdp(sim::MakeTask("Pendulum-v1", ""), model, safety::EnvelopeSettings{});
  sim::Vec obs(3), stim = sim::Vec::Zero(2), action(1), applied(2);
  mdp.Reset(0, obs);
  const sim::Vec first = obs;
  const CoprocessorStep step = mdp.Step(stim, obs, action, applied);
  EXPECT_TRUE(step.model_nonfinite);
  EXPECT_TRUE(step.result.truncated);
  EXPECT_EQ(obs, first);
  EXPECT_EQ(mdp.task().elapsed_steps(), 0);
}

}  // namespace
}  // namespace copac

namespace copac {
namespace {

// M-bar on Pendulum with the packaged world actor as the brain, half of it lesioned, d = 2.
CoprocessorMdp PackagedPendulumMbar(safety::EnvelopeSettings envelope) {
  const nn::Mlp actor = nn::Mlp::Load(std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/actor.mlp");
  return CoprocessorMdp(sim::MakeTask("Pendulum-v1", ""),
                        std::make_unique<brain::MlpBrain>(actor, std::vector<double>{-2.0}, std::vector<double>{2.0},
                                                          brain::MlpBrainSettings{0.5, 0, 2, 0}),
                        envelope);
}

// The per-step path of M-bar (envelope, brain, task) allocates nothing, for both brains.
TEST(CoprocessorMdp, StepsWithoutAllocating) {
  nn::Mlp actor(nn::MlpSettings{{3, 32, 32, 2}});
  std::mt19937_64 rng(0);
  actor.InitUniform(rng);
  CoprocessorMdp mlp_mdp(sim::MakeTask("Pendulum-v1", ""),
                         std::make_unique<brain::MlpBrain>(actor, std::vector<double>{-2.0}, std::vector<double>{2.0},
                                                           brain::MlpBrainSettings{0.5, 1, 2, 1}),
                         safety::EnvelopeSettings{});
  brain::ModularRnnSettings rnn_settings;
  rnn_settings.head_hidden = {32};
  brain::ModularRnn rnn(3, 1, rnn_settings);
  CoprocessorMdp rnn_mdp(sim::MakeTask("Pendulum-v1", ""),
                         std::make_unique<brain::MrnnBrain>(rnn, std::vector<double>{-2.0}, std::vector<double>{2.0},
                                                            brain::ElectrodePreset("bryan", 16)),
                         safety::EnvelopeSettings{});
  for (CoprocessorMdp* mdp : {&mlp_mdp, &rnn_mdp}) {
    sim::Vec obs(3), stim = sim::Vec::Constant(mdp->stim_dim(), 1.0), action(1), applied(mdp->stim_dim());
    mdp->Reset(0, obs);
    mdp->Step(stim, obs, action, applied);
    testing::AllocationCounter counter;
    for (int t = 0; t < 50; ++t) mdp->Step(stim, obs, action, applied);
    EXPECT_EQ(counter.count(), 0u);
  }
}

TEST(CoprocessorMdp, SaveStateContinuesExactlyOnAnMdpBuiltAlike) {
  brain::ModularRnnSettings rnn_settings;
  rnn_settings.head_hidden = {32};
  brain::ModularRnn rnn(3, 1, rnn_settings);
  auto make = [&] {
    return CoprocessorMdp(sim::MakeTask("Pendulum-v1", ""),
                          std::make_unique<brain::MrnnBrain>(rnn, std::vector<double>{-2.0}, std::vector<double>{2.0},
                                                             brain::ElectrodePreset("bryan", 16)),
                          safety::EnvelopeSettings{5.0, 1.0, 40.0});
  };
  CoprocessorMdp a = make(), b = make();
  sim::Vec obs_a(3), obs_b(3), stim(16), act_a(1), act_b(1), applied_a(16), applied_b(16);
  a.Reset(3, obs_a);
  for (int t = 0; t < 7; ++t) {
    stim.setConstant(t % 2 ? 4.0 : -4.0);  // slewing: the envelope changes most of them
    a.Step(stim, obs_a, act_a, applied_a);
  }
  nn::BinaryWriter out;
  a.SaveState(out);
  nn::BinaryReader in(out.bytes(), "state");
  b.LoadState(in);
  EXPECT_EQ(b.envelope_events(), a.envelope_events());
  for (int t = 0; t < 20; ++t) {
    stim.setConstant(std::sin(t) * 5.0);
    const CoprocessorStep sa = a.Step(stim, obs_a, act_a, applied_a);
    const CoprocessorStep sb = b.Step(stim, obs_b, act_b, applied_b);
    ASSERT_EQ(obs_a, obs_b);
    ASSERT_EQ(act_a, act_b);
    ASSERT_EQ(applied_a, applied_b);
    ASSERT_EQ(sa.result.reward, sb.result.reward);
  }
  EXPECT_EQ(a.envelope_events(), b.envelope_events());
  // a record cut short is rejected
  nn::BinaryReader cut(out.bytes().substr(0, out.bytes().size() - 4), "cut");
  EXPECT_THROW(b.LoadState(cut), std::runtime_error);
}

TEST(CoprocessorMdp, AnObservationBeyondFloatIsRefused) {
  // the brains read the observation in float: 1e71 would reach them as inf (fuzz/fuzz_mbar_state
  // found that an accepted 3e71 gives a NaN world action at the next step) and NaN as NaN
  auto make = [] { return PackagedPendulumMbar(safety::EnvelopeSettings{}); };
  CoprocessorMdp a = make();
  sim::Vec obs(3);
  a.Reset(4, obs);
  nn::BinaryWriter task_only, out;
  a.task().SaveState(task_only);
  a.SaveState(out);
  const size_t entry = task_only.bytes().size() + 8 + 8;  // past the observation's count and obs[0]: obs[1]
  for (const double bad : {1e71, std::numeric_limits<double>::quiet_NaN()}) {
    std::string bytes = out.bytes();
    bytes.replace(entry, 8, reinterpret_cast<const char*>(&bad), 8);
    CoprocessorMdp b = make();
    b.Reset(0, obs);
    nn::BinaryReader in(bytes, "state");
    try {
      b.LoadState(in);
      FAIL() << "accepted " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("state: the observation[1] should be finite in float, got"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(CoprocessorMdp, AnMbarNeverResetSavesAStateThatLoads) {
  // a Gymnasium env is pickled before its first reset (AsyncVectorEnv ships it to a worker): the
  // observation it saves must be defined (zeros), not whatever memory the vector was given
  auto make = [] { return PackagedPendulumMbar(safety::EnvelopeSettings{}); };
  CoprocessorMdp a = make(), b = make();
  EXPECT_EQ(a.observation(), sim::Vec::Zero(3));
  nn::BinaryWriter out;
  a.SaveState(out);
  nn::BinaryReader in(out.bytes(), "state");
  EXPECT_NO_THROW(b.LoadState(in));
}

TEST(CoprocessorMdp, SaveStateOfAStatelessBrainRoundTrips) {
  // the MLP brain has no state: its part of the M-bar's state is an empty vector (whose null
  // data() once reached memcpy, undefined behaviour; found by fuzz/fuzz_mbar_state)
  auto make = [] { return PackagedPendulumMbar(safety::EnvelopeSettings{5.0, 1.0, 40.0}); };
  CoprocessorMdp a = make(), b = make();
  ASSERT_EQ(a.brain().brain().state_size(), 0);
  sim::Vec obs_a(3), obs_b(3), stim = sim::Vec::Constant(2, 3.0), act_a(1), act_b(1), applied_a(2), applied_b(2);
  a.Reset(4, obs_a);
  for (int t = 0; t < 3; ++t) a.Step(stim, obs_a, act_a, applied_a);
  nn::BinaryWriter out;
  a.SaveState(out);
  nn::BinaryReader in(out.bytes(), "state");
  b.LoadState(in);
  nn::BinaryWriter again;
  b.SaveState(again);
  EXPECT_EQ(again.bytes(), out.bytes());
  a.Step(stim, obs_a, act_a, applied_a);
  b.Step(stim, obs_b, act_b, applied_b);
  EXPECT_EQ(obs_a, obs_b);
  EXPECT_EQ(applied_a, applied_b);
}

}  // namespace
}  // namespace copac
