#include "copac/mbar_setup.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "brain/brain_registry.h"
#include "brain/mlp_brain.h"
#include "brain/mrnn_brain.h"
#include "nn/mlp.h"
#include "sim/mujoco_guard.h"
#include "sim/registry.h"

namespace copac {
namespace {

// gtest without gmock: what a message should contain
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

const std::string kModels = COPAC_MODELS_DIR;

MbarSetup PendulumSetup(const std::string& brain) {
  MbarSetup setup;
  setup.brain = brain;
  setup.brain_spec.task_id = "Pendulum-v1";  // analytic: no model root needed
  setup.brain_spec.network_roots = {kModels};
  setup.brain_spec.lesion = 0.5;
  setup.brain_spec.injury_seed = 3;
  setup.brain_spec.stim_dim = 2;
  setup.brain_spec.stim_seed = 4;
  return setup;
}

// A brain of one's own, the way docs/design.md "How to add a brain" says: a class deriving from
// brain::Brain plus one RegisterBrain line. It acts (1 - lesion) * stim[0], so the test can see
// that the setup's injury reaches the factory.
class DampedBrain : public brain::Brain {
 public:
  DampedBrain(const sim::TaskSpec& task, const brain::BrainSpec& spec)
      : Brain(task.act_low, task.act_high), obs_dim_(task.obs_dim), stim_dim_(spec.stim_dim), keep_(1 - spec.lesion) {}
  int obs_dim() const override { return obs_dim_; }
  int act_dim() const override { return 1; }
  int stim_dim() const override { return stim_dim_; }
  void Reset(uint64_t) override {}
  void Act(const double*, const double* stim, double* action) override { action[0] = keep_ * stim[0]; }

 private:
  int obs_dim_, stim_dim_;
  double keep_;
};

TEST(BrainRegistry, TheBuiltInBrainsAreItsFirstLines) {
  const std::vector<std::string> names = brain::BrainNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "mlp");
  EXPECT_EQ(names[1], "mrnn");
}

TEST(BrainRegistry, ABrainOfOnesOwnIsOneRegistryLine) {
  brain::RegisterBrain("damped", [](const brain::BrainSpec& spec, const sim::TaskSpec& task) {
    return std::make_unique<DampedBrain>(task, spec);
  });
  const std::vector<std::string> names = brain::BrainNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "damped"), names.end());

  auto mdp = MakeCoprocessorMdp(PendulumSetup("damped"));  // lesion 0.5
  sim::Vec obs(3), stim(2), action(1), applied(2);
  mdp->Reset(0, obs);
  stim << 1.5, 0.0;
  mdp->Step(stim, obs, action, applied);
  EXPECT_DOUBLE_EQ(action[0], 0.75);

  stim << 9.0, 0.0;  // behind the envelope (amplitude 5) like every other brain
  mdp->Step(stim, obs, action, applied);
  EXPECT_DOUBLE_EQ(applied[0], 5.0);
  EXPECT_DOUBLE_EQ(action[0], 2.5);

  EXPECT_THROW(brain::RegisterBrain("damped",
                                    [](const brain::BrainSpec& spec, const sim::TaskSpec& task) {
                                      return std::make_unique<DampedBrain>(task, spec);
                                    }),
               std::invalid_argument);
  EXPECT_THROW(
      brain::RegisterBrain("", [](const brain::BrainSpec& spec,
                                  const sim::TaskSpec& task) { return std::make_unique<DampedBrain>(task, spec); }),
      std::invalid_argument);
  EXPECT_THROW(brain::RegisterBrain("empty", brain::BrainFactory{}), std::invalid_argument);
}

TEST(BrainRegistry, AnUnknownBrainListsTheRegisteredOnes) {
  const sim::TaskSpec task = sim::MakeTask("Pendulum-v1", "")->spec();
  try {
    brain::MakeBrain("transformer", PendulumSetup("mlp").brain_spec, task);
    FAIL() << "an unknown brain was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "unknown brain 'transformer' (known: mlp, mrnn"));
  }
  try {
    MakeCoprocessorMdp(PendulumSetup("transformer"));
    FAIL() << "an unknown brain was composed";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "MbarSetup.brain should be a registered brain (mlp, mrnn"));
    EXPECT_TRUE(Contains(e.what(), "got 'transformer'"));
  }
}

TEST(MbarSetup, ValidateNamesTheFieldTheBoundAndTheValue) {
  const auto message = [](const MbarSetup& setup) {
    try {
      setup.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  MbarSetup s = PendulumSetup("mlp");
  EXPECT_EQ(message(s), "valid");
  s.brain_spec.lesion = 1.5;
  EXPECT_EQ(message(s), "BrainSpec.lesion should be in [0, 1], got 1.5");
  s = PendulumSetup("mlp");
  s.brain_spec.lesion = -0.1;
  EXPECT_EQ(message(s), "BrainSpec.lesion should be in [0, 1], got -0.1");
  s = PendulumSetup("mlp");
  s.brain_spec.stim_dim = 0;
  EXPECT_EQ(message(s), "BrainSpec.stim_dim should be >= 1, got 0");
  s = PendulumSetup("mlp");
  s.brain_spec.task_id = "";
  EXPECT_EQ(message(s), "BrainSpec.task_id should be a task id, got an empty string");
  s = PendulumSetup("mlp");
  s.brain_spec.network_roots.clear();
  EXPECT_EQ(message(s), "BrainSpec.network_roots should be at least one directory, got none");
  s = PendulumSetup("mlp");
  s.brain_spec.electrode_preset = "everywhere";
  EXPECT_EQ(message(s),
            "BrainSpec.electrode_preset should be icml or bryan (or give electrode_layout), got 'everywhere'");
  s = PendulumSetup("mlp");
  s.brain_spec.electrode_preset = "bryan";
  EXPECT_EQ(message(s), "BrainSpec.stim_dim should be 16 (the 'bryan' electrode preset has 16 electrodes), got 2");
  s = PendulumSetup("mlp");
  s.brain_spec.electrode_layout = brain::UnitListLayout(100, {{1}, {2}, {3}}, 1.0, 1.0);
  EXPECT_EQ(message(s), "BrainSpec.stim_dim should be the electrode layout's count, 3, got 2");
  s = PendulumSetup("mlp");
  s.envelope.amplitude = -1.0;
  EXPECT_TRUE(Contains(message(s), "amplitude"));
}

// The composition is the hand-built M-bar of before, bit for bit: the same actor, lesion and units.
TEST(MbarSetup, TheMlpBrainIsTheHandBuiltOne) {
  const MbarSetup setup = PendulumSetup("mlp");
  auto composed = MakeCoprocessorMdp(setup);
  auto task = sim::MakeTask("Pendulum-v1", "");
  const sim::TaskSpec spec = task->spec();
  CoprocessorMdp by_hand(
      std::move(task),
      std::make_unique<brain::MlpBrain>(nn::Mlp::Load(kModels + "/world/Pendulum-v1/actor.mlp"), spec.act_low,
                                        spec.act_high, brain::MlpBrainSettings{0.5, 3, 2, 4}),
      setup.envelope);
  sim::Vec obs_a(3), obs_b(3), stim(2), act_a(1), act_b(1), applied(2);
  composed->Reset(11, obs_a);
  by_hand.Reset(11, obs_b);
  for (int t = 0; t < 50; ++t) {
    stim << std::sin(0.3 * t) * 4, std::cos(0.2 * t) * 4;
    composed->Step(stim, obs_a, act_a, applied);
    by_hand.Step(stim, obs_b, act_b, applied);
    ASSERT_EQ(act_a[0], act_b[0]) << "step " << t;
    ASSERT_EQ(obs_a, obs_b) << "step " << t;
  }
  const auto& units = dynamic_cast<const brain::MlpBrain&>(composed->brain().brain()).stim_units();
  EXPECT_EQ(units, dynamic_cast<const brain::MlpBrain&>(by_hand.brain().brain()).stim_units());
}

// The modular RNN is lesioned in one place (InjuredModularRnn): the composed brain's unit mask is
// the healthy network's after SilenceFraction(M1, lesion, injury_seed).
TEST(MbarSetup, TheModularRnnIsLesionedOnce) {
  brain::BrainSpec spec;
  spec.task_id = "myoElbowPose1D6MRandom-v0";
  spec.network_roots = {"/nonexistent", kModels};  // searched in order
  spec.lesion = 0.5;
  spec.injury_seed = 2;
  const brain::ModularRnn injured = brain::InjuredModularRnn(spec);
  brain::ModularRnn expected = brain::ModularRnn::Load(kModels + "/mrnn/myoElbowPose1D6MRandom-v0.rnn");
  expected.SilenceFraction(brain::Module::kM1, 0.5, 2);
  EXPECT_EQ(injured.unit_mask(), expected.unit_mask());
  EXPECT_EQ(static_cast<int>((injured.unit_mask().head(100).array() == 0).count()), 50);
  spec.lesion = 2.0;
  EXPECT_THROW(brain::InjuredModularRnn(spec), std::invalid_argument);
}

TEST(MbarSetup, AMissingNetworkNamesWhereItLookedAndHowToMakeIt) {
  MbarSetup setup = PendulumSetup("mrnn");  // no modular RNN is trained for Pendulum
  setup.brain_spec.network_roots = {kModels, "/nonexistent"};
  try {
    MakeCoprocessorMdp(setup);
    FAIL() << "a missing network was composed";
  } catch (const sim::ModelFileNotFound& e) {
    EXPECT_TRUE(Contains(e.what(), "mrnn/Pendulum-v1.rnn"));
    EXPECT_TRUE(Contains(e.what(), "/nonexistent/mrnn/Pendulum-v1.rnn"));
    EXPECT_TRUE(Contains(e.what(), "MyoSuite"));
  }
}

TEST(MbarSetup, APythonSteppedTaskGetsTheSameBrain) {
  const MbarSetup setup = PendulumSetup("mlp");
  const sim::TaskSpec spec = sim::MakeTask("Pendulum-v1", "")->spec();
  auto stimulated = MakeStimulatedBrain(setup, spec);
  auto mdp = MakeCoprocessorMdp(setup);
  EXPECT_EQ(stimulated->stim_dim(), 2);
  const double obs[3] = {0.1, -0.2, 0.3}, stim[2] = {2.0, -1.0};
  double applied_a[2], applied_b[2], action_a[1], action_b[1];
  stimulated->Act(obs, stim, applied_a, action_a);
  mdp->brain().Act(obs, stim, applied_b, action_b);
  EXPECT_EQ(action_a[0], action_b[0]);
}

}  // namespace
}  // namespace copac
