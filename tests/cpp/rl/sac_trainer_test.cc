#include "rl/sac_trainer.h"

#include <cstdio>
#include <fstream>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sim/registry.h"
#include "support/alloc_counter.h"
#include "support/file_bytes.h"

namespace copac::rl {
namespace {

SacSettings Small(uint64_t seed) {
  SacSettings s;
  s.hidden = {32, 32};
  s.batch_size = 32;
  s.seed = seed;
  s.buffer_size = 10000;
  return s;
}

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + name;
}

TEST(SacTrainer, SameSeedSameRunOtherSeedOtherRun) {
  SacTrainer a(sim::MakeTask("Pendulum-v1", ""), Small(3));
  SacTrainer b(sim::MakeTask("Pendulum-v1", ""), Small(3));
  SacTrainer c(sim::MakeTask("Pendulum-v1", ""), Small(4));
  a.Run(400);
  b.Run(400);
  c.Run(400);
  EXPECT_TRUE(a.sac().actor().net().parameters() == b.sac().actor().net().parameters());
  EXPECT_FALSE(a.sac().actor().net().parameters() == c.sac().actor().net().parameters());
  EXPECT_EQ(a.sac().updates(), 300);  // one per step after the 100 warm-up steps
}

// A run saved mid-episode and resumed in a fresh process-like trainer ends exactly where the
// uninterrupted run does: same networks, same counters, same next episode.
TEST(SacTrainer, ResumedRunEqualsUninterruptedRun) {
  for (const std::string id : {"Pendulum-v1", "Reacher-v4"}) {
    SCOPED_TRACE(id);
    const std::string root = sim::DefaultModelRoot();
    SacTrainer straight(sim::MakeTask(id, root), Small(7));
    straight.Run(330);
    const TrainerChunk last_straight = straight.Run(170);

    SacTrainer first(sim::MakeTask(id, root), Small(7));
    first.Run(330);
    const std::string path = TempPath("run.ckpt");
    first.Save(path, true);
    auto resumed = SacTrainer::Load(path, sim::MakeTask(id, root));
    const TrainerChunk last_resumed = resumed->Run(170);
    std::remove(path.c_str());

    EXPECT_TRUE(straight.sac().actor().net().parameters() == resumed->sac().actor().net().parameters());
    EXPECT_TRUE(straight.sac().critic(1).parameters() == resumed->sac().critic(1).parameters());
    EXPECT_TRUE(straight.sac().target_critic(0).parameters() == resumed->sac().target_critic(0).parameters());
    EXPECT_EQ(straight.sac().alpha(), resumed->sac().alpha());
    EXPECT_EQ(last_straight.episode_returns, last_resumed.episode_returns);
    EXPECT_EQ(straight.env_steps(), resumed->env_steps());
    EXPECT_EQ(straight.episodes(), resumed->episodes());
  }
}

// Two threads split only independent work (critic 1 versus critic 2, next versus current
// actor pass), so a run on two cores is bitwise the run on one, and resumable by either.
TEST(SacTrainer, TwoThreadsGiveBitwiseTheOneThreadRun) {
  SacSettings two = Small(5);
  two.threads = 2;
  SacTrainer serial(sim::MakeTask("Reacher-v4", sim::DefaultModelRoot()), Small(5));
  SacTrainer parallel(sim::MakeTask("Reacher-v4", sim::DefaultModelRoot()), two);
  const TrainerChunk a = serial.Run(600);
  const TrainerChunk b = parallel.Run(600);
  EXPECT_TRUE(serial.sac().actor().net().parameters() == parallel.sac().actor().net().parameters());
  for (int c = 0; c < 2; ++c) {
    EXPECT_TRUE(serial.sac().critic(c).parameters() == parallel.sac().critic(c).parameters());
    EXPECT_TRUE(serial.sac().target_critic(c).parameters() == parallel.sac().target_critic(c).parameters());
  }
  EXPECT_EQ(serial.sac().alpha(), parallel.sac().alpha());
  EXPECT_EQ(a.episode_returns, b.episode_returns);
  EXPECT_EQ(a.critic_loss, b.critic_loss);
}

TEST(SacSettings, ThreadsMustBeOneOrTwo) {
  SacSettings s = Small(0);
  s.threads = 3;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s.threads = 0;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

TEST(SacTrainer, CorruptTruncatedOrMismatchedCheckpointsAreRejected) {
  SacTrainer trainer(sim::MakeTask("Pendulum-v1", ""), Small(1));
  trainer.Run(150);
  const std::string path = TempPath("bad.ckpt");
  trainer.Save(path, false);
  const std::string bytes = test::ReadFileBytes(path);
  auto write = [&](const std::string& b) { test::WriteFileBytes(path, b); };
  write(bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(SacTrainer::Load(path, sim::MakeTask("Pendulum-v1", "")), std::runtime_error);
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x01;
  write(flipped);
  EXPECT_THROW(SacTrainer::Load(path, sim::MakeTask("Pendulum-v1", "")), std::runtime_error);
  write(bytes);
  EXPECT_THROW(SacTrainer::Load(path, sim::MakeTask("Reacher-v4", sim::DefaultModelRoot())), std::runtime_error);
  EXPECT_NO_THROW(SacTrainer::Load(path, sim::MakeTask("Pendulum-v1", "")));
  std::remove(path.c_str());
}

// A checkpoint's settings decide how large a learner is built: a crafted file asking for a huge
// replay buffer or networks whose parameters it does not hold is refused before anything that
// size is allocated, naming the file and the field.
TEST(SacTrainer, CheckpointsAskingForHugeBuffersOrNetworksAreRefusedBeforeAllocating) {
  SacSettings s = Small(2);
  s.hidden = {8, 8};
  SacTrainer trainer(sim::MakeTask("Pendulum-v1", ""), s);
  trainer.Run(20);
  const std::string path = TempPath("sizes.ckpt");
  trainer.Save(path, false);
  const std::string file = test::ReadFileBytes(path);
  std::remove(path.c_str());
  uint32_t version = 0;
  const std::string payload = nn::ParseChecksummedBytes(file, path, "COPACSAC", 1, &version);
  // the payload starts with the task id (u64 size + 11 bytes), then u32 layer count, the widths,
  // the learning rate (f64) and the buffer size (u64)
  const size_t widths = 8 + 11 + 4, buffer_size = widths + 8 + 8;
  auto restore = [&](const std::string& bytes) {
    nn::BinaryReader in(bytes, "SAC checkpoint 'crafted.sac'");
    return SacTrainer::Restore(in, sim::MakeTask("Pendulum-v1", ""));
  };
  auto expect_refused = [&](const std::string& bytes, const std::string& message) {
    try {
      restore(bytes);
      ADD_FAILURE() << "accepted: " << message;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("crafted.sac"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  std::string huge_buffer = payload;
  const uint64_t capacity = 1ULL << 40;
  std::memcpy(huge_buffer.data() + buffer_size, &capacity, 8);
  expect_refused(huge_buffer,
                 "buffer_size should be at most 119304647 transitions (4 GiB) for this task, got 1099511627776");
  std::string wide = payload;
  int32_t width = 60000;
  std::memcpy(wide.data() + widths, &width, 4);
  std::memcpy(wide.data() + widths + 4, &width, 4);
  expect_refused(wide, "MlpSettings.sizes should be at most 134217728 parameters, got 3600420002 parameters");
  width = 4000;  // within the bounds, but the file does not hold the parameters
  std::memcpy(wide.data() + widths, &width, 4);
  std::memcpy(wide.data() + widths + 4, &width, 4);
  expect_refused(wide, "truncated: the saved hidden sizes need");
  std::string too_wide = payload;
  const int32_t beyond = 100000;
  std::memcpy(too_wide.data() + widths, &beyond, 4);
  expect_refused(too_wide, "sizes[1] should be in [1, 65536], got 100000");
  EXPECT_EQ(restore(payload)->env_steps(), 20);
}

// A task whose reward turns NaN after a few steps.
class PoisonedTask : public sim::Task {
 public:
  PoisonedTask() : Task(Spec()) {}
  int nq() const override { return 1; }
  int nv() const override { return 1; }
  void GetState(Eigen::Ref<sim::Vec> qpos, Eigen::Ref<sim::Vec> qvel) const override { qpos[0] = qvel[0] = 0; }

 private:
  static sim::TaskSpec Spec() {
    sim::TaskSpec s;
    s.id = "poisoned";
    s.obs_dim = s.act_dim = 1;
    s.act_low = {-1};
    s.act_high = {1};
    s.obs_low = {-1};
    s.obs_high = {1};
    s.max_episode_steps = 1000;
    return s;
  }
  void DoReset(std::mt19937_64&, double* obs) override { obs[0] = 0; }
  sim::StepResult DoStep(const double*, double* obs) override {
    obs[0] = 0;
    sim::StepResult r;
    r.reward = ++calls_ > 120 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    return r;
  }
  void DoSetState(const double*, const double*, double* obs) override { obs[0] = 0; }
  void SerializeState(nn::BinaryWriter&) const override {}
  void DeserializeState(nn::BinaryReader&) override {}
  int calls_ = 0;
};

TEST(SacTrainer, NonFiniteRewardStopsTrainingBeforePoisoningTheNetworks) {
  SacTrainer trainer(std::make_unique<PoisonedTask>(), Small(2));
  trainer.Run(120);
  const Vector before = trainer.sac().critic(0).parameters();
  EXPECT_THROW(trainer.Run(10), std::runtime_error);
  EXPECT_TRUE(trainer.sac().critic(0).parameters() == before);
  EXPECT_TRUE(trainer.sac().critic(0).parameters().allFinite());
}

TEST(Sac, ActingAndUpdatingDoNotAllocate) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    SacSettings settings = Small(0);
    settings.threads = threads;
    Sac sac(3, 1, settings);
    double obs[3] = {0.1, 0.2, 0.3}, action[1];
    for (int i = 0; i < 64; ++i) sac.Observe(obs, obs, 1.0, obs, false);
    sac.Act(obs, false, action);
    sac.Act(obs, true, action);
    sac.Update();
    testing::AllocationCounter counter;
    sac.Act(obs, false, action);
    sac.Act(obs, true, action);
    sac.Update();
    EXPECT_EQ(counter.count(), 0u);
  }
}

// Learning test with a small budget: Pendulum from about -1200 (random) to clearly better
// (8000 steps: SAC at 64-64 usually passes -250 between 6000 and 8000 steps).
TEST(SacTrainer, LearnsPendulumInAFewThousandSteps) {
  SacSettings s;
  s.hidden = {64, 64};
  s.batch_size = 100;
  s.seed = 0;
  SacTrainer trainer(sim::MakeTask("Pendulum-v1", ""), s);
  trainer.Run(8000);
  auto eval_task = sim::MakeTask("Pendulum-v1", "");
  const std::vector<double> returns = trainer.Evaluate(*eval_task, 10, 99);
  double mean = 0;
  for (double r : returns) mean += r / returns.size();
  EXPECT_GT(mean, -600.0);
}

}  // namespace
}  // namespace copac::rl
