#include "copac/copac_agent.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/inverse_model_policy.h"
#include "copac/online_protocol.h"
#include "copac/stim_objective.h"
#include "nn/binary_io.h"
#include "sim/registry.h"
#include "support/alloc_counter.h"

namespace copac {
namespace {

// Pendulum's packaged world SAC agent (healthy brain and twin critic)
struct World {
  World()
      : actor(nn::Mlp::Load(Path("actor.mlp"))),
        q1(nn::Mlp::Load(Path("critic0.mlp"))),
        q2(nn::Mlp::Load(Path("critic1.mlp"))) {}
  static std::string Path(const std::string& file) {
    return std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/" + file;
  }
  std::unique_ptr<CoprocessorMdp> Mdp(double lesion, uint64_t seed) const {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto b = std::make_unique<brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                               brain::MlpBrainSettings{lesion, seed, 2, seed});
    return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), safety::EnvelopeSettings{});
  }
  std::unique_ptr<CopacAgent> Agent(CopacSettings settings, uint64_t seed) const {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto model_task = settings.q_update ? sim::MakeTask("Pendulum-v1", "") : nullptr;
    return std::make_unique<CopacAgent>(task->spec(), 2, q1, q2, std::move(model_task), safety::EnvelopeSettings{},
                                        settings, seed);
  }
  nn::Mlp actor, q1, q2;
};

TEST(CopacAgent, RecoversMostOfTheLesionsDeficitWithinFiveEpisodes) {
  World w;
  auto train = w.Mdp(0.5, 0), test = w.Mdp(0.5, 0), healthy = w.Mdp(0.0, 0);
  ZeroStimulation zero(3, 2);
  const double r_healthy = Evaluate(*healthy, zero, 5, 1000).mean;
  const double r_injured = Evaluate(*test, zero, 5, 1000).mean;
  ASSERT_LT(r_injured, r_healthy - 300);  // the lesion hurts
  CopacSettings s;
  s.q_update = false;
  auto agent = w.Agent(s, 0);
  EXPECT_EQ(agent->counters().model_fit_s, 0.0);
  for (int e = 1; e <= 5; ++e) RunEpisode(*train, *agent, 10 + e, true);
  EXPECT_GT(agent->counters().model_fit_s, 0.0);  // the fits' wall time is counted
  const double fit_s = agent->counters().model_fit_s;
  const double r = Evaluate(*test, *agent, 5, 1000).mean;
  EXPECT_EQ(agent->counters().model_fit_s, fit_s);  // evaluating fits nothing
  EXPECT_GE((r - r_injured) / (r_healthy - r_injured), 0.8)
      << "healthy " << r_healthy << " injured " << r_injured << " CopAC " << r;
  EXPECT_EQ(agent->counters().real_steps, 1000);
  EXPECT_EQ(agent->counters().model_fits, 100);  // every 10th step of each 200-step episode
}

TEST(CopacAgent, FitsAnEpisodeThatEndsBetweenTwoFitSteps) {
  // an injured Inverted Double Pendulum falls within a few steps: with fits only at steps 10, 20,
  // ... f-hat was never fitted in 25 episodes, and CopAC decided with its initial weights
  World w;
  auto train = w.Mdp(0.5, 0);
  CopacSettings s;
  s.q_update = false;
  auto agent = w.Agent(s, 0);
  train->task().SetTimeLimit(7);
  for (int e = 1; e <= 3; ++e) RunEpisode(*train, *agent, e, true);
  EXPECT_EQ(agent->counters().model_fits, 3);  // one at the end of each 7-step episode
  train->task().SetTimeLimit(20);
  RunEpisode(*train, *agent, 4, true);
  EXPECT_EQ(agent->counters().model_fits, 5);  // steps 10 and 20, nothing left for the end
}

TEST(CopacAgent, CalibratesQOnModelRolloutsFromTheFourthEpisode) {
  World w;
  auto train = w.Mdp(0.5, 1);
  CopacSettings s;  // CopAC with Q calibration, on the reference's schedule
  s.calibration.fit_period = 50;
  auto agent = w.Agent(s, 1);
  for (int e = 1; e <= 3; ++e) RunEpisode(*train, *agent, e, true);
  EXPECT_EQ(agent->counters().model_steps, 0);
  RunEpisode(*train, *agent, 4, true);
  // the one-time 500-step warm-up, then 5 Pendulum episodes of 200 steps, fitted every 50 steps
  EXPECT_EQ(agent->counters().model_steps, 500 + 5 * 200);
  EXPECT_EQ(agent->counters().calibration_fits, 20);
  EXPECT_TRUE(std::isfinite(agent->counters().last_calibration_loss));
  EXPECT_NE((agent->critic(0).parameters() - w.q1.parameters()).norm(), 0.0f);
  RunEpisode(*train, *agent, 5, true);
  EXPECT_EQ(agent->counters().model_steps, 500 + 10 * 200);  // no second warm-up
}

TEST(CopacAgent, DropsModelTransitionsWhoseBrainModelIsNotFinite) {
  // a loaded state with finite but absurd f-hat weights made M-hat hand a NaN action to the task,
  // which threw out of EndEpisode (found by fuzz/fuzz_policy_state); f-hat is NaN here from the
  // fourth episode's end, when the first calibration phase begins
  World w;
  auto train = w.Mdp(0.5, 1);
  auto agent = w.Agent(CopacSettings{}, 1);
  for (int e = 1; e <= 3; ++e) RunEpisode(*train, *agent, e, true);
  sim::Vec obs(3), next(3), action(1), stim(2), applied(2);
  train->Reset(4, obs);
  for (bool done = false; !done; obs.swap(next)) {
    agent->Act(obs.data(), true, stim.data());
    const CoprocessorStep step = train->Step(stim, next, action, applied);
    done = step.result.terminated || step.result.truncated;
    agent->Observe(Transition{obs.data(), applied.data(), action.data(), step.result.reward, next.data(),
                              step.result.terminated, step.result.truncated});
  }
  agent->brain_model().net().parameters().setConstant(std::numeric_limits<float>::quiet_NaN());
  const nn::Vector q1 = agent->critic(0).parameters();
  agent->EndEpisode();
  // the warm-up's first episode and the phase's five each stop at their first step
  EXPECT_EQ(agent->counters().dropped_nonfinite, 1 + QCalibrationSettings{}.episodes_per_phase);
  EXPECT_EQ(agent->counters().model_steps, 0);
  EXPECT_EQ(agent->counters().calibration_fits, 0);
  EXPECT_EQ(agent->critic(0).parameters(), q1);
}

TEST(CopacAgent, IsDeterministicUnderASeed) {
  World w;
  CopacSettings s;
  s.random_collection = true;
  s.q_update = false;
  double returns[2][3];
  for (auto& run : returns) {
    auto train = w.Mdp(0.5, 2);
    auto agent = w.Agent(s, 7);
    for (int e = 0; e < 3; ++e) run[e] = RunEpisode(*train, *agent, e, true).episode_return;
  }
  for (int e = 0; e < 3; ++e) EXPECT_EQ(returns[0][e], returns[1][e]);
}

TEST(CopacAgent, StimulatesInsideTheBox) {
  World w;
  CopacSettings s;
  s.random_collection = true;
  s.q_update = false;
  auto agent = w.Agent(s, 3);
  const double obs[3] = {0.1, 0.9, -2.0};
  double c[2];
  for (bool training : {true, false}) {
    for (int i = 0; i < 200; ++i) {
      agent->Act(obs, training, c);
      ASSERT_LE(std::abs(c[0]), 5.0);
      ASSERT_LE(std::abs(c[1]), 5.0);
    }
  }
}

TEST(CopacAgent, CollectionNoiseStaysInTheBoxAndOnlyWhileCollecting) {
  World w;
  CopacSettings s;
  s.q_update = false;
  auto plain = w.Agent(s, 3);
  s.collection_noise = 0.5;
  auto noisy = w.Agent(s, 3);
  const double obs[3] = {0.1, 0.9, -2.0};
  double c[2], c_plain[2];
  plain->Act(obs, false, c_plain);
  noisy->Act(obs, false, c);
  EXPECT_EQ(c[0], c_plain[0]);  // evaluation: the argmax itself
  EXPECT_EQ(c[1], c_plain[1]);
  int moved = 0;
  for (int i = 0; i < 200; ++i) {
    noisy->Act(obs, true, c);
    ASSERT_LE(std::abs(c[0]), 5.0);
    ASSERT_LE(std::abs(c[1]), 5.0);
    moved += c[0] != c_plain[0] || c[1] != c_plain[1];  // unchanged where the box clips it back
  }
  EXPECT_GT(moved, 120);
  s.collection_noise = -0.1;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

TEST(CopacAgent, DecidesWithoutAllocating) {
  // the stimulation decision is what a stimulator's control loop would run
  World w;
  auto train = w.Mdp(0.5, 0);
  for (const char* search : {"gradient", "cem", "grid"}) {
    CopacSettings s;
    s.q_update = false;
    s.search = search;
    auto agent = w.Agent(s, 0);
    RunEpisode(*train, *agent, 1, true);
    const double obs[3] = {0.6, -0.8, 1.5};
    double c[2];
    agent->Act(obs, false, c);
    testing::AllocationCounter counter;
    for (int i = 0; i < 10; ++i) agent->Act(obs, false, c);
    EXPECT_EQ(counter.count(), 0u) << "search " << search;
  }
}

// A search of the test's own, added the way docs/design.md says: the best of the box's centre and
// its 2^d corners. It counts its calls, so the test can see the agent decide with it.
class CornerSearch : public StimSearch {
 public:
  CornerSearch(int obs_dim, int stim_dim, double amplitude)
      : objective_(obs_dim, stim_dim, (1 << stim_dim) + 1), points_(objective_.rows(), stim_dim) {
    points_.setZero();
    for (int i = 1; i < points_.rows(); ++i) {
      for (int k = 0; k < stim_dim; ++k) points_(i, k) = ((i - 1) >> k & 1) ? amplitude : -amplitude;
    }
  }
  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) override {
    ++calls;
    objective_.CheckNetworks(f_hat, q1, q2);
    objective_.SetState(obs, f_hat);
    objective_.Evaluate(points_, f_hat, q1, q2, false);
    int best = 0;
    objective_.value().maxCoeff(&best);
    for (int k = 0; k < stim_dim(); ++k) stim[k] = points_(best, k);
    return objective_.value()(best);
  }
  int obs_dim() const override { return objective_.obs_dim(); }
  int stim_dim() const override { return objective_.stim_dim(); }
  static inline long calls = 0;

 private:
  StimObjective objective_;
  nn::Matrix points_;
};

TEST(StimSearchRegistry, ASearchOfOnesOwnIsOneRegistryLine) {
  const StimSearchFactory corners = [](int obs_dim, int stim_dim, double amplitude, int) {
    return std::make_unique<CornerSearch>(obs_dim, stim_dim, amplitude);
  };
  RegisterStimSearch("corners", corners);
  const std::vector<std::string> names = StimSearchNames();
  EXPECT_EQ(names.back(), "corners");
  EXPECT_THROW(RegisterStimSearch("corners", corners), std::invalid_argument);
  EXPECT_THROW(RegisterStimSearch("", corners), std::invalid_argument);
  EXPECT_THROW(RegisterStimSearch("empty", StimSearchFactory{}), std::invalid_argument);

  World w;
  CopacSettings s;
  s.q_update = false;
  s.search = "corners";
  auto agent = w.Agent(s, 0);
  auto train = w.Mdp(0.5, 0);
  RunEpisode(*train, *agent, 1, true);
  const long before = CornerSearch::calls;
  const double obs[3] = {0.6, -0.8, 1.5};
  double c[2];
  agent->Act(obs, false, c);
  EXPECT_EQ(CornerSearch::calls, before + 1);
  for (double ck : c) EXPECT_TRUE(ck == 0.0 || std::abs(ck) == safety::EnvelopeSettings{}.amplitude) << ck;

  // the search's name is part of the agent's state: an agent with another search refuses it
  nn::BinaryWriter out;
  agent->SaveState(out);
  CopacSettings gradient = s;
  gradient.search = "gradient";
  auto other = w.Agent(gradient, 0);
  nn::BinaryReader in(out.bytes(), "state");
  try {
    other->LoadState(in);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("search = corners, this one gradient"), std::string::npos) << e.what();
  }
  // and an unknown name is refused by the settings, listing the registered searches
  CopacSettings unknown = s;
  unknown.search = "annealing";
  try {
    unknown.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("CopacSettings.search should be a registered stimulation search"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("corners"), std::string::npos) << e.what();
  }
}

TEST(CopacSettings, ForMethodSetsTheVariantsAblationsAndNamesTheKnownOnes) {
  const CopacSettings copac = CopacSettings::ForMethod("copac");
  const CopacSettings no_q = CopacSettings::ForMethod("copac-no-qupdate");
  const CopacSettings random = CopacSettings::ForMethod("copac-random");
  EXPECT_TRUE(copac.q_update && !copac.random_collection);
  EXPECT_TRUE(!no_q.q_update && !no_q.random_collection);
  EXPECT_TRUE(!random.q_update && random.random_collection);
  try {
    CopacSettings::ForMethod("sac");
    FAIL() << "an unknown method was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "CopAC's method should be 'copac', 'copac-no-qupdate' or 'copac-random', got 'sac'");
  }
}

TEST(CopacAgent, RejectsWhatDoesNotFit) {
  World w;
  auto spec = sim::MakeTask("Pendulum-v1", "")->spec();
  CopacSettings no_q;
  no_q.q_update = false;
  safety::EnvelopeSettings env;
  EXPECT_THROW(CopacAgent(spec, 0, w.q1, w.q2, nullptr, env, no_q, 0), std::invalid_argument);
  nn::Mlp reacher_sized(nn::StackedMlp(12, {32, 32}, 1, nn::Activation::kRelu, nn::Activation::kIdentity));
  EXPECT_THROW(CopacAgent(spec, 2, reacher_sized, w.q2, nullptr, env, no_q, 0), std::invalid_argument);
  EXPECT_THROW(CopacAgent(spec, 2, w.q1, w.q2, nullptr, env, CopacSettings{}, 0), std::invalid_argument);
  auto train = w.Mdp(0.5, 0);
  CopacAgent three_channels(spec, 3, w.q1, w.q2, nullptr, env, no_q, 0);
  EXPECT_THROW(RunEpisode(*train, three_channels, 0, true), std::invalid_argument);
}

TEST(InverseModelPolicy, LearnsFromRealTransitionsAndStaysInTheBox) {
  World w;
  auto train = w.Mdp(0.5, 0);
  auto spec = train->task().spec();
  InverseModelPolicy policy(spec, 2, 5.0, w.actor, BrainModelSettings{}, 0);
  for (int e = 0; e < 2; ++e) RunEpisode(*train, policy, e, true);
  EXPECT_EQ(policy.inverse_model().size(), 400u);
  const double obs[3] = {1.0, 0.0, 0.5};
  double c[2];
  policy.Act(obs, false, c);
  EXPECT_LE(std::abs(c[0]), 5.0);
  EXPECT_LE(std::abs(c[1]), 5.0);
  EXPECT_THROW(InverseModelPolicy(spec, 2, 5.0, w.q1, BrainModelSettings{}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace copac
