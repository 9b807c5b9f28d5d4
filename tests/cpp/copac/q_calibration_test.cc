#include "copac/q_calibration.h"

#include <cmath>

#include <gtest/gtest.h>

namespace copac {
namespace {

nn::Mlp Critic(uint64_t seed) {
  nn::Mlp q(nn::StackedMlp(2, {16, 16}, 1, nn::Activation::kRelu, nn::Activation::kIdentity));
  std::mt19937_64 rng(seed);
  q.InitUniform(rng);
  return q;
}

double Predict(const nn::Mlp& q, double obs, double action) {
  nn::Matrix x(1, 2);
  x << static_cast<float>(obs), static_cast<float>(action);
  nn::MlpWorkspace ws;
  return q.Forward(x, ws)(0, 0);
}

QCalibrationSettings Fast() {
  QCalibrationSettings s;
  s.lr = 3e-3f;
  s.max_epochs = 200;
  s.patience = 20;
  s.min_improvement = 1e-6;
  return s;
}

TEST(QCalibration, TerminalTransitionsAreFittedToTheirReward) {
  nn::Mlp q1 = Critic(1), q2 = Critic(2);
  QCalibration cal(1, q1, q2, Fast(), 3);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 256; ++i) {
    const double s = u(rng), a = u(rng), next = u(rng), next_a = u(rng);
    cal.Add(&s, &a, /*reward=*/s - 2.0 * a, &next, &next_a, /*terminated=*/true);
  }
  const FitReport report = cal.Fit(q1, q2);
  EXPECT_GT(report.epochs, 10);
  EXPECT_LT(report.loss, 0.01);
  for (const nn::Mlp* q : {&q1, &q2}) {
    EXPECT_NEAR(Predict(*q, 0.5, -0.25), 1.0, 0.15);
    EXPECT_NEAR(Predict(*q, -0.5, 0.5), -1.5, 0.15);
  }
  // the targets followed by Polyak averaging: moved from the start, not all the way
  const nn::Mlp start = Critic(1);
  const double moved = (cal.target(0).parameters() - start.parameters()).norm();
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, (q1.parameters() - start.parameters()).norm());
}

TEST(QCalibration, BootstrapsThroughTheDoneMask) {
  // one self-looping transition with reward 1: Q -> 1 / (1 - gamma) = 2 unless it terminates
  for (bool terminated : {false, true}) {
    nn::Mlp q1 = Critic(5), q2 = Critic(6);
    QCalibrationSettings s = Fast();
    s.gamma = 0.5;
    s.tau = 1.0;  // targets = critics after every step: plain fitted Q iteration
    s.max_epochs = 400;
    s.min_improvement = 0.0;
    QCalibration cal(1, q1, q2, s, 7);
    const double obs = 0.3, a = -0.2;
    for (int i = 0; i < 64; ++i) cal.Add(&obs, &a, 1.0, &obs, &a, terminated);
    cal.Fit(q1, q2);
    EXPECT_NEAR(Predict(q1, obs, a), terminated ? 1.0 : 2.0, 0.1) << "terminated " << terminated;
  }
}

TEST(QCalibration, RejectsBadInput) {
  nn::Mlp q1 = Critic(1), q2 = Critic(2);
  QCalibration cal(1, q1, q2, QCalibrationSettings{}, 0);
  EXPECT_THROW(cal.Fit(q1, q2), std::logic_error);
  const double s = 0.1, a = NAN;
  EXPECT_THROW(cal.Add(&s, &a, 0.0, &s, &s, false), std::invalid_argument);
  EXPECT_EQ(cal.size(), 0u);
  nn::Mlp wide(nn::StackedMlp(2, {8}, 1, nn::Activation::kRelu, nn::Activation::kIdentity));
  cal.Add(&s, &s, 0.0, &s, &s, false);
  EXPECT_THROW(cal.Fit(wide, q2), std::invalid_argument);
  QCalibrationSettings bad;
  bad.tau = 0.0;
  EXPECT_THROW(QCalibration(1, q1, q2, bad, 0), std::invalid_argument);
  EXPECT_THROW(QCalibration(2, q1, q2, QCalibrationSettings{}, 0), std::invalid_argument);  // no action inputs left
}

}  // namespace
}  // namespace copac
