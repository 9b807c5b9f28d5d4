#include "copac/mbpo_stimulation_policy.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/online_protocol.h"
#include "copac/termination.h"
#include "sim/registry.h"
#include "support/alloc_counter.h"
#include "support/small_mbpo.h"

namespace copac {
namespace {

// M-bar on Pendulum: the packaged healthy brain, lesioned, stimulated on two channels.
std::unique_ptr<CoprocessorMdp> PendulumMdp(double lesion, uint64_t seed) {
  const nn::Mlp actor = nn::Mlp::Load(std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/actor.mlp");
  auto task = sim::MakeTask("Pendulum-v1", "");
  auto b = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                             brain::MlpBrainSettings{lesion, seed, 2, seed});
  return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), safety::EnvelopeSettings{});
}

// Transitions of M-bar under uniformly random stimulation, as the model sees them.
struct Data {
  std::vector<std::array<double, 3>> obs, next;
  std::vector<std::array<double, 2>> stim;  // in [-1, 1] units
  std::vector<double> reward;
};

Data Collect(int steps, uint64_t seed) {
  auto mdp = PendulumMdp(0.5, 0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Data d;
  sim::Vec obs(3), next(3), stim(2), action(1), applied(2);
  mdp->Reset(seed, obs);
  int t = 0;
  for (int i = 0; i < steps; ++i) {
    stim << u(rng), u(rng);
    const CoprocessorStep s = mdp->Step(stim, next, action, applied);
    d.obs.push_back({obs[0], obs[1], obs[2]});
    d.stim.push_back({applied[0] / 5.0, applied[1] / 5.0});
    d.next.push_back({next[0], next[1], next[2]});
    d.reward.push_back(s.result.reward);
    obs = next;
    if (++t == 200) {
      mdp->Reset(seed + i, obs);
      t = 0;
    }
  }
  return d;
}

TEST(MbpoSettings, DefaultsAreTheSpecs) {
  MbpoSettings s;
  EXPECT_EQ(s.model.members, 7);
  EXPECT_EQ(s.model.elites, 5);
  EXPECT_EQ(s.model.hidden, (std::vector<int>{200, 200, 200, 200}));
  EXPECT_FLOAT_EQ(s.model.lr, 1e-3f);
  EXPECT_FLOAT_EQ(s.model.weight_decay, 1e-5f);
  EXPECT_EQ(s.model.batch_size, 256);
  EXPECT_DOUBLE_EQ(s.model.holdout_ratio, 0.2);
  EXPECT_EQ(s.model.patience, 5);
  EXPECT_EQ(s.model_train_period, 250);
  EXPECT_EQ(s.rollouts_per_step, 400);
  EXPECT_EQ(s.updates_per_step, 40);
  EXPECT_EQ(s.sac.hidden, (std::vector<int>{512, 512}));
  EXPECT_FALSE(s.sac.auto_alpha);
  EXPECT_FLOAT_EQ(s.sac.init_alpha, 0.2f);
  EXPECT_EQ(s.sac.target_update_interval, 4);
  MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, s);
  EXPECT_NEAR(policy.sac().alpha(), 0.2, 1e-6);
  // the horizon schedule: 1 until epoch 20, 15 from epoch 150, floor of the line between
  EXPECT_EQ(policy.HorizonAt(1), 1);
  EXPECT_EQ(policy.HorizonAt(20), 1);
  EXPECT_EQ(policy.HorizonAt(25), 1);
  EXPECT_EQ(policy.HorizonAt(85), 8);  // 1 + 14 * 65 / 130
  EXPECT_EQ(policy.HorizonAt(150), 15);
  EXPECT_EQ(policy.HorizonAt(1000), 15);
}

TEST(MbpoSettings, BadValuesNameTheField) {
  MbpoSettings s;
  s.model.elites = 8;
  try {
    MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elites"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MbpoStimulationPolicy("NoSuchTask-v0", 3, 2, safety::EnvelopeSettings{}, test::SmallMbpoSettings(0)),
               std::invalid_argument);
  EXPECT_THROW(MbpoStimulationPolicy("Reacher-v4", 3, 2, safety::EnvelopeSettings{}, test::SmallMbpoSettings(0)),
               std::invalid_argument);  // Reacher observes 11 values
}

TEST(Termination, RulesOnTheObservation) {
  float pendulum[3] = {1, 0, 100};
  EXPECT_FALSE(TerminationFor("Pendulum-v1", 3)(pendulum));
  float idp[11] = {0};
  idp[3] = idp[4] = 1.0f;  // upright: y = 1.2
  EXPECT_FALSE(TerminationFor("InvertedDoublePendulum-v4", 11)(idp));
  idp[1] = std::sin(0.6f), idp[3] = std::cos(0.6f);  // first pole tilted by 0.6 rad: y = 0.99
  EXPECT_TRUE(TerminationFor("InvertedDoublePendulum-v4", 11)(idp));
  float elbow[9] = {0, 0, 6.0f};
  EXPECT_FALSE(TerminationFor("myoElbowPose1D6MRandom-v0", 9)(elbow));
  elbow[2] = -6.5f;
  EXPECT_TRUE(TerminationFor("myoElbowPose1D6MRandom-v0", 9)(elbow));
  float hand[115] = {0};
  hand[61] = 0.2f;
  EXPECT_FALSE(TerminationFor("myoHandReachFixed-v0", 115)(hand));
  hand[75] = 0.1f;  // norm 0.224
  EXPECT_TRUE(TerminationFor("myoHandReachFixed-v0", 115)(hand));
}

// The double pendulum's rule on the observation agrees with the simulator's at every step.
TEST(Termination, InvertedDoublePendulumAgreesWithTheSimulator) {
  auto task = sim::MakeTask("InvertedDoublePendulum-v4", sim::DefaultModelRoot());
  const TerminationFn rule = TerminationFor("InvertedDoublePendulum-v4", 11);
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sim::Vec obs(11);
  int terminations = 0;
  for (int episode = 0; episode < 20; ++episode) {
    task->Reset(episode, obs);
    for (int t = 0; t < 1000; ++t) {
      sim::Vec action(1);
      action[0] = u(rng);
      const sim::StepResult r = task->Step(action, obs);
      float o[11];
      for (int j = 0; j < 11; ++j) o[j] = static_cast<float>(obs[j]);
      ASSERT_EQ(rule(o), r.terminated) << "episode " << episode << " step " << t;
      if (r.terminated) {
        ++terminations;
        break;
      }
    }
  }
  EXPECT_GT(terminations, 10);
}

// The model's hold-out error on unseen M-bar transitions falls as its data grows (the sizes of docs/spec.md §9).
TEST(MbpoModel, HeldOutErrorFallsWithMoreData) {
  const Data test = Collect(500, 99);
  auto test_mse = [&](int n) {
    const Data train = Collect(n, 7);
    MbpoModelSettings s;
    s.max_epochs = 40;
    MbpoModel model(3, 2, n, s, 1);
    for (int i = 0; i < n; ++i)
      model.Add(train.obs[i].data(), train.stim[i].data(), train.reward[i], train.next[i].data());
    const ModelFitStats fit = model.Fit();
    EXPECT_GT(fit.epochs, 0);
    EXPECT_EQ(fit.holdout_rows, n / 5);
    // the elites' mean prediction on the unseen transitions
    nn::Matrix x(500, 5), y(500, 4);
    for (int i = 0; i < 500; ++i) {
      for (int j = 0; j < 3; ++j) {
        x(i, j) = test.obs[i][j];
        y(i, j) = test.next[i][j] - test.obs[i][j];
      }
      x(i, 3) = test.stim[i][0];
      x(i, 4) = test.stim[i][1];
      y(i, 3) = test.reward[i];
    }
    nn::EnsembleWorkspace ws;
    model.ensemble().Reserve(ws, 500);
    double mse = 0.0;
    for (int e : model.elites()) {
      std::vector<int> only(8, 0);
      for (int k = e + 1; k <= 7; ++k) only[k] = 500;
      model.ensemble().Forward(x, only, ws);
      mse += model.ensemble().GroupMse(y, ws, e) / model.elites().size();
    }
    return mse;
  };
  const double small = test_mse(200), large = test_mse(2000);
  std::printf("held-out MSE on 500 unseen transitions: %.4f after 200, %.4f after 2000\n", small, large);
  EXPECT_LT(large, 0.5 * small);
}

TEST(MbpoStimulationPolicy, ActsRandomlyUntilTheFirstFitThenRollsOutAndLearns) {
  auto mdp = PendulumMdp(0.5, 0);
  MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, test::SmallMbpoSettings(0));
  RunEpisode(*mdp, policy, 1, true);  // 200 steps: fits at 50, 100, 150, 200
  const MbpoCounters& c = policy.counters();
  EXPECT_EQ(c.real_steps, 200);
  EXPECT_EQ(c.model_fits, 4);
  EXPECT_EQ(c.episodes, 1);
  // rollouts from step 50 on (horizon 1, Pendulum never terminates): 151 steps x 16
  EXPECT_EQ(c.model_steps, 151 * 16);
  EXPECT_EQ(policy.sac().buffer().size(), 151 * 16);
  // updates once the model buffer holds a minibatch (32): from the second rollout step on
  EXPECT_EQ(c.updates, 150 * 2);
  EXPECT_EQ(c.dropped_nonfinite, 0);
  EXPECT_EQ(policy.model().size(), 200);
  EXPECT_TRUE(std::isfinite(c.last_update.critic_loss));
  EXPECT_GT(c.last_fit.epochs, 0);
  // evaluation neither stores nor learns, and is deterministic
  const Evaluation a = Evaluate(*mdp, policy, 2, 50), b = Evaluate(*mdp, policy, 2, 50);
  EXPECT_EQ(a.returns, b.returns);
  EXPECT_EQ(c.real_steps, 200);
}

TEST(MbpoStimulationPolicy, RejectsANonFiniteRealTransition) {
  MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, test::SmallMbpoSettings(0));
  const double obs[3] = {1, 0, 0}, next[3] = {1, 0, NAN}, stim[2] = {0, 0}, act[1] = {0};
  EXPECT_THROW(policy.Observe(Transition{obs, stim, act, -1.0, next, false, false}), std::runtime_error);
  EXPECT_EQ(policy.model().size(), 0);
}

TEST(MbpoStimulationPolicy, SameSeedSameRun) {
  auto run = [](uint64_t seed) {
    auto mdp = PendulumMdp(0.5, 0);
    MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, test::SmallMbpoSettings(seed));
    std::vector<double> returns;
    for (int e = 1; e <= 2; ++e) returns.push_back(RunEpisode(*mdp, policy, e, true).episode_return);
    returns.push_back(Evaluate(*mdp, policy, 2, 77).mean);
    return std::make_pair(returns, nn::Vector(policy.sac().actor().net().parameters()));
  };
  const auto a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.second, c.second);
}

// A member whose predictions are not finite: its rollouts are dropped and counted, and nothing
// non-finite reaches the model buffer.
TEST(MbpoStimulationPolicy, DropsAndCountsNonFinitePredictions) {
  auto mdp = PendulumMdp(0.5, 0);
  MbpoSettings s = test::SmallMbpoSettings(1);
  s.rollouts_per_step = 200;
  MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, s);
  for (int step = 0; step < 50;) {  // real steps up to the first fit
    const EpisodeResult r = RunEpisode(*mdp, policy, 5, true);
    step += r.steps;
  }
  ASSERT_TRUE(policy.model().fitted());
  const long stored = policy.sac().buffer().size(), dropped = policy.counters().dropped_nonfinite;
  ASSERT_EQ(dropped, 0);
  const int poisoned = policy.model().elites()[0];
  auto& ensemble = policy.model().ensemble();
  ensemble.bias(poisoned, ensemble.num_layers() - 1)[0] = NAN;  // the first output's mean
  policy.Rollouts();
  const long lost = policy.counters().dropped_nonfinite;
  EXPECT_GT(lost, 0);    // about 200 / elites
  EXPECT_LT(lost, 200);  // the other elite's rollouts are stored
  EXPECT_EQ(policy.sac().buffer().size(), std::min<long>(s.sac.buffer_size, stored + 200 - lost));
  rl::Batch batch;
  copac::Rng rng(0);
  policy.sac().buffer().Sample(20000, rng, batch);
  EXPECT_TRUE(batch.next_obs.allFinite());
  EXPECT_TRUE(batch.reward.allFinite());
  policy.Updates();  // learns from finite data only
  EXPECT_TRUE(std::isfinite(policy.counters().last_update.critic_loss));
}

// At the sizes of docs/spec.md: after warm-up, a fit, a step's rollouts and its SAC updates allocate nothing.
TEST(MbpoStimulationPolicy, FitRolloutsAndUpdatesDoNotAllocate) {
  MbpoSettings s;
  s.model.max_epochs = 2;
  s.updates_per_step = 2;
  s.real_buffer_size = 1000;
  s.horizon_min = 3;  // exercise multi-step rollouts
  s.horizon_max = 3;
  MbpoStimulationPolicy policy("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, s);
  const Data d = Collect(300, 3);
  for (int i = 0; i < 300; ++i) policy.model().Add(d.obs[i].data(), d.stim[i].data(), d.reward[i], d.next[i].data());
  policy.model().Fit();
  policy.Rollouts();
  policy.Updates();
  const double obs[3] = {0.5, 0.5, 0.1};
  double stim[2];
  policy.Act(obs, true, stim);
  policy.Act(obs, false, stim);
  ASSERT_GT(policy.counters().updates, 0);
  testing::AllocationCounter counter;
  policy.model().Fit();
  policy.Rollouts();
  policy.Updates();
  policy.Act(obs, true, stim);
  policy.Act(obs, false, stim);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(policy.counters().model_steps, 2 * 3 * 400);
}

}  // namespace
}  // namespace copac
