#include "copac/sac_stimulation_policy.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/online_protocol.h"
#include "sim/registry.h"
#include "support/alloc_counter.h"

namespace copac {
namespace {

// M-bar on Pendulum: the packaged healthy brain, lesioned, stimulated on two channels.
std::unique_ptr<CoprocessorMdp> PendulumMdp(double lesion, uint64_t seed, safety::EnvelopeSettings envelope = {}) {
  const nn::Mlp actor = nn::Mlp::Load(std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/actor.mlp");
  auto task = sim::MakeTask("Pendulum-v1", "");
  auto b = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                             brain::MlpBrainSettings{lesion, seed, 2, seed});
  return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), envelope);
}

// Small networks so that the tests stay fast; the schedule is SB3's.
rl::SacSettings Small(uint64_t seed) {
  rl::SacSettings s;
  s.hidden = {32, 32};
  s.batch_size = 32;
  s.buffer_size = 2000;
  s.seed = seed;
  return s;
}

// A transition with a world action SAC does not read.
Transition MakeTransition(const double* obs, const double* applied, double reward, const double* next, bool terminated,
                          bool truncated) {
  static const double kAction[1] = {0.0};
  return Transition{obs, applied, kAction, reward, next, terminated, truncated};
}

TEST(SacStimulationPolicy, DefaultsAreStableBaselines3s) {
  SacStimulationPolicy policy(3, 2, safety::EnvelopeSettings{}, rl::SacSettings{});
  const rl::SacSettings& s = policy.sac().settings();
  EXPECT_EQ(s.hidden, (std::vector<int>{256, 256}));
  EXPECT_FLOAT_EQ(s.lr, 3e-4f);
  EXPECT_EQ(s.batch_size, 256);
  EXPECT_FLOAT_EQ(s.tau, 0.005f);
  EXPECT_FLOAT_EQ(s.gamma, 0.99f);
  EXPECT_EQ(s.learning_starts, 100);
  EXPECT_EQ(s.gradient_steps, 1);
  EXPECT_TRUE(s.auto_alpha);
  EXPECT_FLOAT_EQ(policy.sac().target_entropy(), -2.0f);  // -d
  EXPECT_EQ(policy.amplitude(), 5.0);
}

TEST(SacStimulationPolicy, WarmsUpThenTakesOneGradientStepPerRealStep) {
  auto mdp = PendulumMdp(0.5, 0);
  SacStimulationPolicy policy(3, 2, safety::EnvelopeSettings{}, Small(0));
  RunEpisode(*mdp, policy, 1, true);  // 200 steps: 100 random, updates after the 101st
  EXPECT_EQ(policy.counters().real_steps, 200);
  EXPECT_EQ(policy.counters().updates, 100);
  EXPECT_EQ(policy.counters().episodes, 1);
  EXPECT_EQ(policy.sac().buffer().size(), 200);
  RunEpisode(*mdp, policy, 2, true);
  EXPECT_EQ(policy.counters().updates, 300);
  // evaluation episodes neither store nor learn
  Evaluate(*mdp, policy, 2, 50);
  EXPECT_EQ(policy.counters().real_steps, 400);
  EXPECT_EQ(policy.counters().updates, 300);
  EXPECT_TRUE(std::isfinite(policy.counters().last_update.critic_loss));
}

TEST(SacStimulationPolicy, StimulatesInsideTheBoxAndEvaluatesDeterministically) {
  safety::EnvelopeSettings envelope;
  envelope.amplitude = 2.0;
  SacStimulationPolicy policy(3, 2, envelope, Small(3));
  const double obs[3] = {0.1, 0.9, -2.0};
  double c[2], first[2];
  double largest = 0.0;
  for (int i = 0; i < 300; ++i) {
    policy.Act(obs, true, c);  // warm-up: uniform in the box
    for (double v : c) {
      ASSERT_LE(std::abs(v), 2.0);
      largest = std::max(largest, std::abs(v));
    }
  }
  EXPECT_GT(largest, 1.9);  // the whole box, not the learner's [-1, 1]
  policy.Act(obs, false, first);
  for (int i = 0; i < 5; ++i) {
    policy.Act(obs, false, c);
    EXPECT_EQ(c[0], first[0]);
    EXPECT_EQ(c[1], first[1]);
  }
  EXPECT_LE(std::abs(first[0]), 2.0);
}

TEST(SacStimulationPolicy, LearnsFromTheStimulationTheBrainReceivedInUnitsOfTheBox) {
  SacStimulationPolicy policy(3, 2, safety::EnvelopeSettings{}, Small(0));  // amplitude 5
  const double obs[3] = {1, 2, 3}, next[3] = {4, 5, 6}, applied[2] = {5.0, -2.5};
  policy.Observe(MakeTransition(obs, applied, -1.5, next, /*terminated=*/true, false));
  copac::Rng rng(0);
  rl::Batch batch;
  policy.sac().buffer().Sample(1, rng, batch);
  EXPECT_FLOAT_EQ(batch.action(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(batch.action(0, 1), -0.5f);
  EXPECT_FLOAT_EQ(batch.reward[0], -1.5f);
  EXPECT_FLOAT_EQ(batch.next_obs(0, 2), 6.0f);
  EXPECT_EQ(batch.not_done[0], 0.0f);  // terminated: no bootstrapping

  SacStimulationPolicy timed_out(3, 2, safety::EnvelopeSettings{}, Small(0));
  timed_out.Observe(MakeTransition(obs, applied, -1.5, next, false, /*truncated=*/true));
  timed_out.sac().buffer().Sample(1, rng, batch);
  EXPECT_EQ(batch.not_done[0], 1.0f);  // a time limit still bootstraps
}

TEST(SacStimulationPolicy, StoresTheEnvelopesStimulationNotTheRequestedOne) {
  // a slew limit of 0.5 per step: the brain never receives a change larger than 0.5, so every
  // stored stimulation of the first step (from zero) is within 0.5 / 5 = 0.1 of zero
  safety::EnvelopeSettings envelope;
  envelope.max_slew = 0.5;
  auto mdp = PendulumMdp(0.5, 0, envelope);
  SacStimulationPolicy policy(3, 2, envelope, Small(0));
  sim::Vec obs(3), next(3), action(1), stim(2), applied(2);
  mdp->Reset(1, obs);
  policy.Act(obs.data(), true, stim.data());
  ASSERT_GT(stim.cwiseAbs().maxCoeff(), 0.5);  // the request exceeds the slew limit
  const CoprocessorStep step = mdp->Step(stim, next, action, applied);
  ASSERT_TRUE(step.envelope.changed);
  policy.Observe(Transition{obs.data(), applied.data(), action.data(), step.result.reward, next.data(), false, false});
  copac::Rng rng(0);
  rl::Batch batch;
  policy.sac().buffer().Sample(1, rng, batch);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(batch.action(0, k), applied[k] / 5.0, 1e-6);
  EXPECT_LE(batch.action.cwiseAbs().maxCoeff(), 0.1f + 1e-6f);
}

TEST(SacStimulationPolicy, IsDeterministicUnderASeed) {
  double returns[3][4];
  const uint64_t seeds[3] = {7, 7, 8};
  for (int run = 0; run < 3; ++run) {
    auto train = PendulumMdp(0.5, 2), test = PendulumMdp(0.5, 2);
    SacStimulationPolicy policy(3, 2, safety::EnvelopeSettings{}, Small(seeds[run]));
    for (int e = 0; e < 2; ++e) {
      returns[run][2 * e] = RunEpisode(*train, policy, e, true).episode_return;
      returns[run][2 * e + 1] = Evaluate(*test, policy, 2, 100).mean;
    }
  }
  for (int i = 0; i < 4; ++i) EXPECT_EQ(returns[0][i], returns[1][i]) << i;
  EXPECT_NE(returns[0][2], returns[2][2]);  // another seed, another run
}

TEST(SacStimulationPolicy, ActsAndLearnsWithoutAllocating) {
  auto mdp = PendulumMdp(0.5, 0);
  SacStimulationPolicy policy(3, 2, safety::EnvelopeSettings{}, Small(0));
  RunEpisode(*mdp, policy, 1, true);  // past the warm-up; every scratch buffer sized
  const double obs[3] = {0.6, -0.8, 1.5}, next[3] = {0.5, -0.9, 1.2}, applied[2] = {1.0, -3.0};
  double c[2];
  policy.Act(obs, false, c);
  {
    testing::AllocationCounter counter;
    for (int i = 0; i < 10; ++i) policy.Act(obs, false, c);  // the evaluation path
    EXPECT_EQ(counter.count(), 0u) << "evaluation Act";
  }
  {
    testing::AllocationCounter counter;
    for (int i = 0; i < 5; ++i) {
      policy.Act(obs, true, c);
      policy.Observe(MakeTransition(obs, applied, -1.0, next, false, false));  // stores and updates
    }
    EXPECT_EQ(counter.count(), 0u) << "training Act + Observe";
  }
}

TEST(SacStimulationPolicy, RejectsWhatDoesNotFit) {
  safety::EnvelopeSettings env;
  EXPECT_THROW(SacStimulationPolicy(0, 2, env, Small(0)), std::invalid_argument);
  EXPECT_THROW(SacStimulationPolicy(3, 0, env, Small(0)), std::invalid_argument);
  safety::EnvelopeSettings no_box;
  no_box.amplitude = 0.0;
  EXPECT_THROW(SacStimulationPolicy(3, 2, no_box, Small(0)), std::invalid_argument);
  rl::SacSettings bad = Small(0);
  bad.batch_size = 0;
  EXPECT_THROW(SacStimulationPolicy(3, 2, env, bad), std::invalid_argument);

  auto mdp = PendulumMdp(0.5, 0);
  SacStimulationPolicy three_channels(3, 3, env, Small(0));
  EXPECT_THROW(RunEpisode(*mdp, three_channels, 0, true), std::invalid_argument);

  SacStimulationPolicy policy(3, 2, env, Small(0));
  const double obs[3] = {0, 0, 0}, applied[2] = {0, 0}, bad_next[3] = {0, NAN, 0};
  EXPECT_THROW(policy.Observe(MakeTransition(obs, applied, NAN, obs, false, false)), std::runtime_error);
  EXPECT_THROW(policy.Observe(MakeTransition(obs, applied, 0.0, bad_next, false, false)), std::runtime_error);
  EXPECT_EQ(policy.sac().buffer().size(), 0);
  EXPECT_EQ(policy.counters().real_steps, 0);
}

}  // namespace
}  // namespace copac
