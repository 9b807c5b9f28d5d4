#include "sim/mujoco_task.h"

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "sim/mujoco_guard.h"

namespace copac::sim {
namespace {

// A hinge with an absurd gear: a unit control makes qacc overflow, so MuJoCo 2.2 flags a bad
// state and silently resets the data inside mj_step.
constexpr char kExplodingModel[] = R"(
<mujoco>
  <option timestep="0.01"/>
  <worldbody>
    <body>
      <joint name="hinge" type="hinge" axis="0 0 1"/>
      <geom type="capsule" size="0.05" fromto="0 0 0 0.5 0 0" mass="1"/>
    </body>
  </worldbody>
  <actuator><motor joint="hinge" gear="1e300"/></actuator>
</mujoco>)";

class TinyTask : public MujocoTask {
 public:
  explicit TinyTask(const std::string& path) : MujocoTask(SymmetricBoxSpec("tiny", 2, 1e9, 1, 1.0, 10), path, 2) {}

 private:
  void Observe(double* obs) const override {
    obs[0] = d()->qpos[0];
    obs[1] = d()->qvel[0];
  }
  void DoReset(std::mt19937_64&, double* obs) override {
    mj_resetData(m(), d());
    const double qpos = 0.3, qvel = 0.0;
    SetQposQvel(&qpos, &qvel);
    Observe(obs);
  }
  StepResult DoStep(const double* action, double* obs) override {
    StepResult r;
    r.unstable = !Simulate(action);
    Observe(obs);
    return r;
  }
};

class MujocoTaskTest : public ::testing::Test {
 protected:
  void SetUp() override { std::ofstream(path_) << kExplodingModel; }
  void TearDown() override { std::remove(path_.c_str()); }
  // one file per test: ctest runs tests in parallel processes
  std::string path_ =
      ::testing::TempDir() + "/" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".xml";
};

TEST_F(MujocoTaskTest, BadStateEndsTheEpisodeWithAFlag) {
  TinyTask task(path_);
  EXPECT_DOUBLE_EQ(task.spec().dt, 0.02);
  Vec obs(2), act(1);
  task.Reset(0, obs);
  act << 0.0;
  StepResult r = task.Step(act, obs);
  EXPECT_FALSE(r.unstable);
  EXPECT_FALSE(r.truncated);
  act << 1.0;
  r = task.Step(act, obs);
  EXPECT_TRUE(r.unstable);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(task.episode_active());
}

TEST_F(MujocoTaskTest, MissingAndBrokenModelsThrow) {
  EXPECT_THROW(TinyTask("/nonexistent/model.xml"), ModelFileNotFound);
  std::ofstream(path_) << "<mujoco><worldbody><body><joint type='nonsense'/></body></worldbody></mujoco>";
  EXPECT_THROW(TinyTask task(path_), MujocoError);
}

TEST(MujocoGuard, MujocoErrorsBecomeExceptions) {
  InstallMujocoHandlers();
  EXPECT_THROW(mju_error("deliberate test error"), MujocoError);
}

TEST_F(MujocoTaskTest, RejectsBadActions) {
  TinyTask task(path_);
  Vec obs(2), act(1), wrong(2);
  EXPECT_THROW(task.Step(act.setZero(), obs), std::logic_error);  // before Reset
  task.Reset(0, obs);
  act << std::nan("");
  EXPECT_THROW(task.Step(act, obs), std::invalid_argument);
  EXPECT_THROW(task.Step(wrong.setZero(), obs), std::invalid_argument);
  act << 0.0;
  EXPECT_NO_THROW(task.Step(act, obs));
}

}  // namespace
}  // namespace copac::sim

namespace copac::sim {
namespace {

// A checkpoint is untrusted: a saved MuJoCo header whose stack pointer or contact count lies
// outside the model's arrays is refused, never restored.
TEST_F(MujocoTaskTest, RefusesASavedStateWithOutOfRangeCounters) {
  TinyTask task(path_), restored(path_);
  Vec obs(2), act(1);
  task.Reset(0, obs);
  task.Step(act.setZero(), obs);
  nn::BinaryWriter out;
  task.SaveState(out);
  const std::string bytes = out.bytes();
  // the saved header sits just before the saved buffer, which ends the record
  const size_t header = bytes.size() - task.data()->nbuffer - offsetof(mjData, buffer);
  for (auto [field, offset] : {std::pair{"pstack", offsetof(mjData, pstack)}, {"ncon", offsetof(mjData, ncon)}}) {
    std::string crafted = bytes;
    const int bad = -5;
    std::memcpy(crafted.data() + header + offset, &bad, sizeof bad);
    nn::BinaryReader in(crafted, "crafted checkpoint");
    try {
      restored.LoadState(in);
      ADD_FAILURE() << "a negative " << field << " was restored";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  nn::BinaryReader good(bytes, "checkpoint");
  restored.LoadState(good);  // the untouched record still loads
  EXPECT_EQ(restored.elapsed_steps(), 1);
}

}  // namespace
}  // namespace copac::sim
