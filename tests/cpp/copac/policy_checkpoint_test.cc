#include "copac/policy_checkpoint.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "brain/mlp_brain.h"
#include "copac/copac_agent.h"
#include "copac/inverse_model_policy.h"
#include "copac/mbpo_stimulation_policy.h"
#include "copac/online_protocol.h"
#include "copac/sac_stimulation_policy.h"
#include "sim/registry.h"
#include "support/small_mbpo.h"

namespace copac {
namespace {

std::string ModelPath(const std::string& file) { return std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/" + file; }

struct Fixture {
  Fixture()
      : actor(nn::Mlp::Load(ModelPath("actor.mlp"))),
        q1(nn::Mlp::Load(ModelPath("critic0.mlp"))),
        q2(nn::Mlp::Load(ModelPath("critic1.mlp"))),
        spec(sim::MakeTask("Pendulum-v1", "")->spec()) {}
  std::unique_ptr<CoprocessorMdp> Mdp() const {
    auto task = sim::MakeTask("Pendulum-v1", "");
    auto b =
        std::make_unique<brain::MlpBrain>(actor, spec.act_low, spec.act_high, brain::MlpBrainSettings{0.5, 0, 2, 0});
    return std::make_unique<CoprocessorMdp>(std::move(task), std::move(b), safety::EnvelopeSettings{});
  }
  nn::Mlp actor, q1, q2;
  sim::TaskSpec spec;
};

using Factory = std::function<std::unique_ptr<StimulationPolicy>(const Fixture&)>;

std::unique_ptr<StimulationPolicy> Copac(const Fixture& f) {
  CopacSettings s;
  s.calibration.first_episode = 2;  // a calibration phase before the checkpoint and after it
  s.calibration.warmup_steps = 50;
  s.calibration.episodes_per_phase = 1;
  s.calibration.fit_period = 100;
  return std::make_unique<CopacAgent>(f.spec, 2, f.q1, f.q2, sim::MakeTask("Pendulum-v1", ""),
                                      safety::EnvelopeSettings{}, s, 3);
}
std::unique_ptr<StimulationPolicy> Inverse(const Fixture& f) {
  return std::make_unique<InverseModelPolicy>(f.spec, 2, 5.0, f.actor, BrainModelSettings{}, 4);
}
std::unique_ptr<StimulationPolicy> Sac(const Fixture&) {
  rl::SacSettings s;
  s.hidden = {32, 32};
  s.learning_starts = 100;
  s.buffer_size = 2000;
  s.seed = 5;
  return std::make_unique<SacStimulationPolicy>(3, 2, safety::EnvelopeSettings{}, s);
}
std::unique_ptr<StimulationPolicy> Mbpo(const Fixture&) {
  MbpoSettings s = test::SmallMbpoSettings(6);
  s.real_buffer_size = 300;  // full, and wrapped, by the checkpoint
  return std::make_unique<MbpoStimulationPolicy>("Pendulum-v1", 3, 2, safety::EnvelopeSettings{}, s);
}

std::string StateBytes(const StimulationPolicy& policy) {
  nn::BinaryWriter out;
  policy.SaveState(out);
  return out.bytes();
}

class PolicyCheckpoint : public ::testing::TestWithParam<std::pair<const char*, Factory>> {};

TEST_P(PolicyCheckpoint, ARestoredPolicyContinuesExactlyLikeTheOriginal) {
  Fixture f;
  const Factory& make = GetParam().second;
  auto original = make(f);
  auto mdp = f.Mdp();
  for (int e = 1; e <= 2; ++e) RunEpisode(*mdp, *original, 10 + e, true);
  const std::string path = ::testing::TempDir() + "/policy_" + GetParam().first + ".bin";
  SavePolicyState(*original, path);
  auto restored = make(f);
  LoadPolicyState(*restored, path);
  EXPECT_EQ(StateBytes(*restored), StateBytes(*original));
  auto mdp_b = f.Mdp();
  for (int e = 3; e <= 4; ++e) {
    const EpisodeResult a = RunEpisode(*mdp, *original, 10 + e, true);
    const EpisodeResult b = RunEpisode(*mdp_b, *restored, 10 + e, true);
    EXPECT_EQ(a.episode_return, b.episode_return) << "episode " << e;
  }
  EXPECT_EQ(Evaluate(*mdp, *original, 2, 99).returns, Evaluate(*mdp_b, *restored, 2, 99).returns);
  EXPECT_EQ(StateBytes(*restored), StateBytes(*original));
  std::remove(path.c_str());
}

TEST_P(PolicyCheckpoint, TruncatedStateOrAnotherPolicysStateIsRefusedWithAClearError) {
  Fixture f;
  const Factory& make = GetParam().second;
  auto policy = make(f);
  auto mdp = f.Mdp();
  RunEpisode(*mdp, *policy, 1, true);
  const std::string bytes = StateBytes(*policy);
  // a cut anywhere (every byte of small states, ~300 cuts of large ones) throws, never crashes
  const size_t step = std::max<size_t>(1, bytes.size() / 300);
  for (size_t cut = 0; cut < bytes.size(); cut += step) {
    auto fresh = make(f);
    nn::BinaryReader in(bytes.substr(0, cut), "state");
    EXPECT_THROW(fresh->LoadState(in), std::runtime_error) << "cut at " << cut << " of " << bytes.size();
  }
  auto other = std::string(GetParam().first) == "sac" ? Inverse(f) : Sac(f);
  nn::BinaryReader in(bytes, "state");
  try {
    other->LoadState(in);
    FAIL() << "another policy's state was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds the state of"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(EveryLearner, PolicyCheckpoint,
                         ::testing::Values(std::make_pair("copac", Factory(Copac)),
                                           std::make_pair("inverse", Factory(Inverse)),
                                           std::make_pair("sac", Factory(Sac)), std::make_pair("mbpo", Factory(Mbpo))),
                         [](const auto& info) { return std::string(info.param.first); });

TEST(PolicyCheckpointFile, ACountLargerThanTheDataIsRefusedBeforeAllocating) {
  nn::BinaryWriter out;
  out.WriteU64(uint64_t{1} << 60);  // a corrupt count: 2^60 floats
  nn::BinaryReader in(out.bytes(), "state");
  std::vector<float> values;
  try {
    in.ReadFloatVector(values, "the buffer");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the buffer claims 1152921504606846976 items"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(values.empty());
}

TEST(PolicyCheckpointFile, ACopacStateWithANegativeModelStepCountIsRefused) {
  // the M-hat step count sits 56 bytes before the end of a CopAC state (then the calibration fit
  // count, the two losses, the two searches' unconverged solves and the dropped M-hat
  // transitions); -1 there once loaded, and the next calibration's
  // warm-up ran until the count reached warmup_steps, 2^63 steps later (found by fuzz/fuzz_policy_state)
  Fixture f;
  auto agent = Copac(f);
  auto mdp = f.Mdp();
  RunEpisode(*mdp, *agent, 1, true);
  std::string bytes = StateBytes(*agent);
  const uint64_t minus_one = ~uint64_t{0};
  bytes.replace(bytes.size() - 56, 8, reinterpret_cast<const char*>(&minus_one), 8);
  auto fresh = Copac(f);
  nn::BinaryReader in(bytes, "state");
  try {
    fresh->LoadState(in);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the M-hat step count should be in [0, 2^53], got 18446744073709551615"),
              std::string::npos)
        << e.what();
  }
}

TEST(PolicyCheckpointFile, TheFitAndSearchCountersSurviveARestore) {
  // an lm fit cut at one iteration never converges, and the L-BFGS search counts its own
  // unconverged solves: a resumed run's progress.csv must go on from these counts, not from 0
  Fixture f;
  auto make = [&f] {
    CopacSettings s;
    s.search = "lbfgs";
    s.q_update = false;
    s.model.fitter = BrainModelFitter::kLm;
    s.model.lm.max_iterations = 1;
    return std::make_unique<CopacAgent>(f.spec, 2, f.q1, f.q2, nullptr, safety::EnvelopeSettings{}, s, 3);
  };
  auto agent = make();
  auto mdp = f.Mdp();
  for (int e = 1; e <= 2; ++e) RunEpisode(*mdp, *agent, e, true);
  ASSERT_GT(agent->counters().model_fits_not_converged, 0);
  auto restored = make();
  nn::BinaryReader in(StateBytes(*agent), "state");
  restored->LoadState(in);
  EXPECT_EQ(restored->counters().model_fits_not_converged, agent->counters().model_fits_not_converged);
  EXPECT_EQ(restored->search_not_converged(), agent->search_not_converged());
  EXPECT_EQ(StateBytes(*restored), StateBytes(*agent));

  // states of the older formats still load, with the counts they lack at 0: "CopacAgent/3" is
  // /4 without the recording model (this agent has none); "CopacAgent/2" has no dropped-transition
  // count at the end; "CopacAgent/1" neither, nor the unconverged-fit count before the M-hat step
  // count, nor the search counts; both saved the search as its index among the four built-in ones
  // (lbfgs: 3) where /3 saves its name
  const std::string v4 = StateBytes(*agent);
  std::string v3 = v4;
  v3.replace(v3.find("CopacAgent/4"), 12, "CopacAgent/3");
  auto from_v3 = make();
  nn::BinaryReader in_v3(v3, "state");
  from_v3->LoadState(in_v3);
  EXPECT_EQ(StateBytes(*from_v3), v4);
  auto older = [](std::string bytes, const std::string& tag) {
    const size_t at = bytes.find("CopacAgent/3");
    const int32_t lbfgs = 3;
    bytes.replace(at + 12, 8 + std::string("lbfgs").size(), reinterpret_cast<const char*>(&lbfgs), 4);
    return bytes.replace(at, 12, tag);
  };
  const std::string v2 = older(v3.substr(0, v3.size() - 8), "CopacAgent/2");
  const std::string v1 = older(v3.substr(0, v3.size() - 64) + v3.substr(v3.size() - 56, 32), "CopacAgent/1");
  auto from_v2 = make();
  nn::BinaryReader in_v2(v2, "state");
  from_v2->LoadState(in_v2);
  EXPECT_EQ(from_v2->counters().model_fits_not_converged, agent->counters().model_fits_not_converged);
  EXPECT_EQ(from_v2->counters().dropped_nonfinite, 0);
  auto old = make();
  nn::BinaryReader in_v1(v1, "state");
  old->LoadState(in_v1);
  EXPECT_EQ(old->counters().model_fits_not_converged, 0);
  EXPECT_EQ(old->search_not_converged(), 0);
  EXPECT_EQ(old->counters().real_steps, agent->counters().real_steps);
}

TEST(PolicyCheckpointFile, OtherDimensionsAreNamed) {
  Fixture f;
  auto sac = Sac(f);
  const std::string path = ::testing::TempDir() + "/policy_dims.bin";
  SavePolicyState(*sac, path);
  rl::SacSettings s;
  s.hidden = {32, 32};
  s.buffer_size = 100;
  SacStimulationPolicy three(3, 3, safety::EnvelopeSettings{}, s);
  try {
    LoadPolicyState(three, path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("saved for obs_dim 3 and stim_dim 2, this policy has 3 and 3"),
              std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace copac
