#include "sim/tasks/pendulum.h"

#include <cmath>

#include <gtest/gtest.h>

namespace copac::sim {
namespace {

TEST(Pendulum, OneStepMatchesGymnasiumFormulas) {
  Pendulum task;
  Vec obs(3), qpos(1), qvel(1), act(1);
  qpos << 3.5;  // beyond pi: the cost uses the wrapped angle 3.5 - 2 pi
  qvel << -1.25;
  task.SetState(qpos, qvel, obs);
  act << 2.7;  // clipped to 2
  const StepResult r = task.Step(act, obs);
  const double th = 3.5 - 2 * M_PI;
  EXPECT_NEAR(r.reward, -(th * th + 0.1 * 1.25 * 1.25 + 0.001 * 4.0), 1e-12);
  const double thdot = -1.25 + (15.0 * std::sin(3.5) + 3.0 * 2.0) * 0.05;
  EXPECT_NEAR(obs[2], thdot, 1e-12);
  EXPECT_NEAR(obs[0], std::cos(3.5 + thdot * 0.05), 1e-12);
  EXPECT_NEAR(obs[1], std::sin(3.5 + thdot * 0.05), 1e-12);
  EXPECT_FALSE(r.terminated);
}

TEST(Pendulum, SpeedIsClippedAndTimeLimitTruncates) {
  Pendulum task;
  Vec obs(3), act(1);
  act << 2.0;
  task.Reset(5, obs);
  StepResult r;
  for (int i = 0; i < 200; ++i) {
    ASSERT_FALSE(r.truncated) << "truncated early at step " << i;
    r = task.Step(act, obs);
    EXPECT_LE(std::abs(obs[2]), 8.0);
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_THROW(task.Step(act, obs), std::logic_error);
}

TEST(Pendulum, ResetIsUniformInTheGymnasiumBox) {
  Pendulum task;
  Vec obs(3), qpos(1), qvel(1);
  for (uint64_t seed = 0; seed < 200; ++seed) {
    task.Reset(seed, obs);
    task.GetState(qpos, qvel);
    EXPECT_LE(std::abs(qpos[0]), M_PI);
    EXPECT_LE(std::abs(qvel[0]), 1.0);
  }
}

TEST(Pendulum, PerturbationScalesGravityAndObservations) {
  Pendulum nominal, heavy, scaled;
  heavy.SetPerturbation(Perturbation{1.4, 1.0});
  scaled.SetPerturbation(Perturbation{1.0, 0.7});
  Vec a(3), b(3), c(3), act(1);
  act << 0.3;
  nominal.Reset(4, a);
  heavy.Reset(4, b);
  scaled.Reset(4, c);
  EXPECT_EQ(a, b);  // gravity acts from the first step on
  EXPECT_EQ(c, 0.7 * a);
  nominal.Step(act, a);
  heavy.Step(act, b);
  scaled.Step(act, c);
  // angular acceleration 3 g / (2 l) sin(theta) + ...: only the gravity term differs
  EXPECT_NE(a[2], b[2]);
  EXPECT_EQ(c, 0.7 * a);
  heavy.SetPerturbation({});
  EXPECT_EQ(heavy.perturbation().gravity_scale, 1.0);
  EXPECT_THROW(heavy.SetPerturbation(Perturbation{0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(heavy.SetPerturbation(Perturbation{1.0, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace copac::sim
