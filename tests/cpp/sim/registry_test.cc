#include "sim/registry.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/mujoco_guard.h"
#include "support/alloc_counter.h"
#include "sim/tasks/myo_hand_reach.h"
#include "sim/tasks/myo_task.h"

namespace copac::sim {
namespace {

// The model files are installed by `python -m copac_cpp.assets` (the setup script).
TEST(Registry, EveryTaskRunsAndIsDeterministic) {
  const std::string root = DefaultModelRoot();
  for (const std::string& id : TaskIds()) {
    SCOPED_TRACE(id);
    auto a = MakeTask(id, root);
    auto b = MakeTask(id, root);
    const TaskSpec& spec = a->spec();
    EXPECT_EQ(spec.id, id);
    Vec obs_a(spec.obs_dim), obs_b(spec.obs_dim), act(spec.act_dim);
    a->Reset(42, obs_a);
    b->Reset(42, obs_b);
    EXPECT_TRUE(obs_a == obs_b);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int t = 0; t < 20 && a->episode_active(); ++t) {
      for (int i = 0; i < spec.act_dim; ++i) act[i] = spec.act_high[i] * u(rng);
      const StepResult ra = a->Step(act, obs_a);
      const StepResult rb = b->Step(act, obs_b);
      ASSERT_TRUE(obs_a == obs_b);
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_TRUE(std::isfinite(ra.reward));
      EXPECT_FALSE(ra.unstable);
    }
  }
}

TEST(Registry, UnknownIdAndMissingModelsThrow) {
  EXPECT_THROW(MakeTask("Hopper-v4", DefaultModelRoot()), std::invalid_argument);
  EXPECT_THROW(MakeTask("Swimmer-v4", "/nonexistent"), ModelFileNotFound);
  EXPECT_THROW(MakeTask("myoHandReachFixed-v0", "/nonexistent"), ModelFileNotFound);
}

TEST(MyoTask, MuscleCommandIsMyoSuitesSigmoid) {
  EXPECT_NEAR(MyoTask::MuscleCommand(0.5), 0.5, 1e-15);
  EXPECT_NEAR(MyoTask::MuscleCommand(0.0), 1.0 / (1.0 + std::exp(2.5)), 1e-15);
  EXPECT_NEAR(MyoTask::MuscleCommand(1.0), 1.0 / (1.0 + std::exp(-2.5)), 1e-15);
}

TEST(MyoTask, HandStartsAtQpos0WithFixedTargetsAndZeroActivation) {
  auto task = MakeTask("myoHandReachFixed-v0", DefaultModelRoot());
  auto* hand = dynamic_cast<MyoHandReach*>(task.get());
  ASSERT_NE(hand, nullptr);
  Vec obs(115);
  hand->Reset(3, obs);
  for (int i = 0; i < 46; ++i) EXPECT_EQ(obs[i], 0.0) << i;    // qpos and qvel*dt
  for (int i = 76; i < 115; ++i) EXPECT_EQ(obs[i], 0.0) << i;  // activations
  const auto target = hand->target();
  for (int k = 0; k < 15; ++k) {
    EXPECT_EQ(target[k], MyoHandReach::kFixedTargets[k]);
    EXPECT_NEAR(obs[61 + k], target[k] - obs[46 + k], 1e-15);  // reach_err = target - tip
  }
}

}  // namespace
}  // namespace copac::sim

namespace copac::sim {
namespace {

// A saved state continues bit for bit in a fresh task: the checkpoint mechanism of trainers.
TEST(TaskState, SaveLoadContinuesExactly) {
  for (const std::string& id : TaskIds()) {
    SCOPED_TRACE(id);
    auto a = MakeTask(id, DefaultModelRoot());
    auto b = MakeTask(id, DefaultModelRoot());
    const TaskSpec& spec = a->spec();
    Vec obs_a(spec.obs_dim), obs_b(spec.obs_dim), act(spec.act_dim);
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-1, 1);
    auto random_action = [&] {
      for (int i = 0; i < spec.act_dim; ++i) act[i] = spec.act_high[i] * u(rng);
      return act;
    };
    a->Reset(9, obs_a);
    for (int t = 0; t < 3; ++t) a->Step(0.1 * random_action(), obs_a);
    nn::BinaryWriter out;
    a->SaveState(out);
    b->Reset(1234, obs_b);  // some other episode, overwritten by the load
    nn::BinaryReader in(out.bytes(), "state");
    b->LoadState(in);
    EXPECT_TRUE(in.AtEnd());
    EXPECT_EQ(b->elapsed_steps(), 3);
    for (int t = 0; t < 10 && a->episode_active(); ++t) {
      random_action();
      const StepResult ra = a->Step(act, obs_a);
      const StepResult rb = b->Step(act, obs_b);
      ASSERT_TRUE(obs_a == obs_b) << "step " << t;
      ASSERT_EQ(ra.reward, rb.reward) << "step " << t;
    }
    // the next reset draws from the same RNG on both
    a->Reset(77, obs_a);
    b->Reset(77, obs_b);
    EXPECT_TRUE(obs_a == obs_b);
    // a state of another task is refused
    auto other = MakeTask(id == "Pendulum-v1" ? "Swimmer-v4" : "Pendulum-v1", DefaultModelRoot());
    nn::BinaryReader wrong(out.bytes(), "state");
    EXPECT_THROW(other->LoadState(wrong), std::runtime_error);
  }
}

TEST(TaskTimeLimit, ChangesTruncationAndStepsOnAfterTheEnd) {
  auto task = MakeTask("Reacher-v4", DefaultModelRoot());
  Vec obs(11), action = Vec::Zero(2);
  EXPECT_THROW(task->ContinueEpisode(), std::logic_error);
  EXPECT_THROW(task->SetTimeLimit(0), std::invalid_argument);
  task->SetTimeLimit(3);
  task->Reset(0, obs);
  EXPECT_FALSE(task->Step(action, obs).truncated);
  EXPECT_FALSE(task->Step(action, obs).truncated);
  EXPECT_TRUE(task->Step(action, obs).truncated);
  EXPECT_THROW(task->Step(action, obs), std::logic_error);
  task->ContinueEpisode();
  EXPECT_TRUE(task->Step(action, obs).truncated);  // past the limit, as Gymnasium's TimeLimit
  EXPECT_EQ(task->elapsed_steps(), 4);
  task->SetTimeLimit(Task::kNoTimeLimit);
  task->Reset(0, obs);
  for (int t = 0; t < 200; ++t) ASSERT_FALSE(task->Step(action, obs).truncated);
}

// A task of one's own, added as docs/design.md ("How to add a task") says: a class deriving from
// Task and one registry line. A point on a line, pushed by the action, rewarded for staying at 0.
class Drift : public Task {
 public:
  Drift() : Task(Spec()) {}
  int nq() const override { return 1; }
  int nv() const override { return 0; }
  void GetState(Eigen::Ref<Vec> qpos, Eigen::Ref<Vec>) const override { qpos[0] = x_; }

 private:
  static TaskSpec Spec() {
    TaskSpec spec;
    spec.id = "Drift-v0";
    spec.obs_dim = spec.act_dim = 1;
    spec.act_low = spec.obs_low = {-1.0};
    spec.act_high = spec.obs_high = {1.0};
    spec.max_episode_steps = 10;
    spec.dt = 0.1;
    return spec;
  }
  void DoReset(std::mt19937_64& rng, double* obs) override {
    obs[0] = x_ = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
  }
  StepResult DoStep(const double* action, double* obs) override {
    obs[0] = x_ += 0.1 * action[0];
    return StepResult{-x_ * x_};
  }
  void DoSetState(const double* qpos, const double*, double* obs) override { obs[0] = x_ = qpos[0]; }
  void SerializeState(nn::BinaryWriter& out) const override { out.WriteF64(x_); }
  void DeserializeState(nn::BinaryReader& in) override { x_ = in.ReadF64(); }
  double x_ = 0.0;
};

TEST(Registry, ATaskOfOnesOwnIsOneRegistryLine) {
  RegisterTask("Drift-v0", [](const std::string&) { return std::make_unique<Drift>(); });
  const std::vector<std::string> ids = TaskIds();
  EXPECT_EQ(ids.back(), "Drift-v0");
  auto task = MakeTask("Drift-v0", "unused");
  Vec obs(1), push = Vec::Constant(1, 1.0);
  task->Reset(3, obs);
  const double start = obs[0];
  int steps = 0;
  StepResult r;
  while (task->episode_active()) {
    r = task->Step(push, obs);
    ++steps;
  }
  EXPECT_EQ(steps, 10);  // the base class's time limit
  EXPECT_TRUE(r.truncated && !r.terminated);
  EXPECT_NEAR(obs[0], start + 1.0, 1e-12);
  task->Reset(4, obs);
  EXPECT_THROW(task->Step(Vec::Constant(1, NAN), obs), std::invalid_argument);  // the base class checks the action
  // an id twice, or an empty one, is refused by name
  try {
    RegisterTask("Drift-v0", [](const std::string&) { return std::make_unique<Drift>(); });
    FAIL() << "a second Drift-v0 was registered";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "RegisterTask: task id 'Drift-v0' is already registered");
  }
  EXPECT_THROW(RegisterTask("", [](const std::string&) { return std::make_unique<Drift>(); }), std::invalid_argument);
  EXPECT_THROW(RegisterTask("Pendulum-v1", nullptr), std::invalid_argument);
}

TEST(TaskInfo, TermsAreWrittenWithoutAllocating) {
  for (const char* id : {"Reacher-v4", "Swimmer-v4", "myoElbowPose1D6MRandom-v0", "myoHandReachFixed-v0"}) {
    auto task = MakeTask(id, DefaultModelRoot());
    ASSERT_FALSE(task->info_names().empty()) << id;
    ASSERT_EQ(task->info_values().size(), static_cast<Eigen::Index>(task->info_names().size()));
    Vec obs(task->spec().obs_dim), action = Vec::Constant(task->spec().act_dim, 0.3);
    task->Reset(1, obs);
    const StepResult first = task->Step(action, obs);
    if (!task->episode_active()) task->ContinueEpisode();
    // the terms add up to the reward: Reacher's two terms, MyoSuite's dense
    if (std::string(id) == "Reacher-v4") EXPECT_DOUBLE_EQ(task->info_values().sum(), first.reward);
    if (std::string(id).rfind("myo", 0) == 0) {
      const auto& names = task->info_names();
      const auto dense = std::find(names.begin(), names.end(), "dense") - names.begin();
      EXPECT_EQ(task->info_values()[dense], first.reward);
    }
    testing::AllocationCounter counter;
    for (int t = 0; t < 20; ++t) {
      if (!task->episode_active()) task->ContinueEpisode();  // the hand ends early (far), and steps on
      task->Step(action, obs);
    }
    EXPECT_EQ(counter.count(), 0u) << id;
  }
}

}  // namespace
}  // namespace copac::sim
