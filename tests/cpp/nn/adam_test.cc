#include "nn/adam.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace copac::nn {
namespace {

// First step by hand: m_hat = g and v_hat = g^2, so each parameter moves by lr * g / (|g| + eps).
TEST(Adam, FirstStepMovesByLrTimesSign) {
  Adam adam(AdamSettings{0.1f}, 2);
  Vector p(2), g(2);
  p << 1.0f, -2.0f;
  g << 0.5f, -0.1f;
  adam.Step(p, g);
  EXPECT_NEAR(p[0], 0.9f, 1e-6);
  EXPECT_NEAR(p[1], -1.9f, 1e-6);
  EXPECT_EQ(adam.step_count(), 1);
}

// Three steps with weight decay against the update rule evaluated in double by hand.
TEST(Adam, MatchesHandComputedStepsWithWeightDecay) {
  const double lr = 0.01, b1 = 0.8, b2 = 0.9, eps = 1e-3, wd = 0.1;
  Adam adam(AdamSettings{float(lr), float(b1), float(b2), float(eps), float(wd)}, 1);
  Vector p(1), g(1);
  p << 0.5f;
  double pd = 0.5, m = 0, v = 0;
  const double grads[3] = {0.3, -0.7, 0.05};
  for (int t = 1; t <= 3; ++t) {
    g << float(grads[t - 1]);
    adam.Step(p, g);
    const double gd = grads[t - 1] + wd * pd;
    m = b1 * m + (1 - b1) * gd;
    v = b2 * v + (1 - b2) * gd * gd;
    const double m_hat = m / (1 - std::pow(b1, t)), v_hat = v / (1 - std::pow(b2, t));
    pd -= lr * m_hat / (std::sqrt(v_hat) + eps);
    EXPECT_NEAR(p[0], pd, 1e-6) << "step " << t;
  }
}

TEST(Adam, ResetForgetsMomentsAndValidatesSettings) {
  Adam adam(AdamSettings{}, 3);
  Vector p = Vector::Ones(3), g = Vector::Ones(3);
  adam.Step(p, g);
  adam.Reset();
  EXPECT_EQ(adam.step_count(), 0);
  EXPECT_EQ(adam.first_moment().squaredNorm(), 0.0f);
  EXPECT_THROW(Adam(AdamSettings{-1.0f}, 3), std::invalid_argument);
  EXPECT_THROW(Adam(AdamSettings{1e-3f, 1.0f}, 3), std::invalid_argument);
  Vector wrong(2);
  EXPECT_THROW(adam.Step(p, wrong), std::invalid_argument);
}

TEST(Adam, SerializeRoundTrip) {
  Adam adam(AdamSettings{}, 4);
  Vector p = Vector::Random(4), g = Vector::Random(4);
  adam.Step(p, g);
  adam.Step(p, g);
  BinaryWriter out;
  adam.Serialize(out);
  Adam restored(AdamSettings{}, 4);
  BinaryReader in(out.bytes(), "test");
  restored.Deserialize(in);
  EXPECT_EQ(restored.step_count(), 2);
  EXPECT_TRUE(restored.first_moment() == adam.first_moment());
  EXPECT_TRUE(restored.second_moment() == adam.second_moment());
  Adam wrong(AdamSettings{}, 5);
  BinaryReader again(out.bytes(), "test");
  EXPECT_THROW(wrong.Deserialize(again), std::runtime_error);
}

// A checkpoint's optimiser state is untrusted: absurd step counts, non-finite or negative moments
// and truncated moments are refused, and a refused state leaves the optimiser as it was.
TEST(Adam, CraftedStatesAreRefusedAndLeaveTheOptimiserAsItWas) {
  auto state = [](uint64_t n, uint64_t t, float m, float v, size_t floats) {
    BinaryWriter out;
    out.WriteU64(n);
    out.WriteU64(t);
    for (size_t i = 0; i < floats; ++i) out.WriteFloats(&m, 1);
    for (size_t i = 0; i < floats; ++i) out.WriteFloats(&v, 1);
    return out.bytes();
  };
  auto refused = [](const std::string& bytes, const std::string& message) {
    Adam adam(AdamSettings{}, 3);
    BinaryReader in(bytes, "file 'x.sac'");
    try {
      adam.Deserialize(in);
      ADD_FAILURE() << "accepted a state that should be refused: " << message;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("file 'x.sac'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
    EXPECT_EQ(adam.step_count(), 0);
    EXPECT_TRUE(adam.first_moment().isZero(0) && adam.second_moment().isZero(0));
  };
  refused(state(3, 1ULL << 60, 0.1f, 0.1f, 3), "step count should be in [0, 2^53], got 1152921504606846976");
  refused(state(3, 2, std::numeric_limits<float>::quiet_NaN(), 0.1f, 3), "first moment is not finite");
  refused(state(3, 2, 0.1f, -1.0f, 3), "second moment should be finite and >= 0");
  refused(state(3, 2, 0.1f, 0.1f, 2), "truncated");
  Adam adam(AdamSettings{}, 3);
  BinaryReader in(state(3, 2, 0.1f, 0.1f, 3), "ok");
  adam.Deserialize(in);
  EXPECT_EQ(adam.step_count(), 2);
  EXPECT_FLOAT_EQ(adam.second_moment()[2], 0.1f);
}

}  // namespace
}  // namespace copac::nn
