#include "rl/gaussian_policy.h"

#include <gtest/gtest.h>

#include "base/random.h"

namespace copac::rl {
namespace {

// L = sum(w .* a) + sum(v .* log_prob) with the noise held fixed, against central differences.
TEST(SquashedGaussianPolicy, BackwardMatchesFiniteDifferences) {
  SquashedGaussianPolicy policy(3, 2, {8, 8});
  std::mt19937_64 engine(4);
  policy.net().InitUniform(engine);
  Rng rng(5);
  PolicySample sample;
  const int b = 6;
  sample.noise.resize(b, 2);
  FillStandardNormal(rng, sample.noise.data(), sample.noise.size());
  Matrix obs = Matrix::Random(b, 3);
  Matrix w = Matrix::Random(b, 2);
  Vector v = Vector::Random(b);
  auto loss = [&]() {
    policy.Sample(obs, sample);
    return static_cast<double>((sample.action.array() * w.array()).sum() + sample.log_prob.dot(v));
  };
  loss();
  policy.Backward(w, v, sample);
  const Vector analytic = policy.net().gradients();
  Vector& p = policy.net().parameters();
  const float h = 1e-3f;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const float saved = p[i];
    p[i] = saved + h;
    const double up = loss();
    p[i] = saved - h;
    const double down = loss();
    p[i] = saved;
    const double numeric = (up - down) / (2 * h);
    EXPECT_NEAR(analytic[i], numeric, 3e-3 + 2e-2 * std::abs(numeric)) << "parameter " << i;
  }
}

TEST(SquashedGaussianPolicy, LogProbIsTheDensityOfTheSquashedSample) {
  // one action dimension, mean 0 and log_std 0 (zero weights): u ~ N(0, 1), a = tanh(u)
  SquashedGaussianPolicy policy(1, 1, {4});
  policy.net().parameters().setZero();
  PolicySample sample;
  sample.noise.resize(1, 1);
  sample.noise(0, 0) = 0.7f;
  policy.Sample(Matrix::Zero(1, 1), sample);
  const double a = std::tanh(0.7);
  const double expected = -0.5 * 0.49 - 0.5 * std::log(2 * M_PI) - std::log(1 - a * a + 1e-6);
  EXPECT_NEAR(sample.action(0, 0), a, 1e-6);
  EXPECT_NEAR(sample.log_prob[0], expected, 1e-5);
}

TEST(SquashedGaussianPolicy, LogStdIsClampedAndItsGradientStops) {
  SquashedGaussianPolicy policy(1, 1, {2});
  Vector& p = policy.net().parameters();
  p.setZero();
  // output bias of log_std (the last parameter) far above the clamp
  p[p.size() - 1] = 5.0f;
  PolicySample sample;
  sample.noise = Matrix::Constant(1, 1, 0.3f);
  policy.Sample(Matrix::Zero(1, 1), sample);
  EXPECT_NEAR(sample.std(0, 0), std::exp(2.0f), 1e-4);
  policy.Backward(Matrix::Ones(1, 1), Vector::Ones(1), sample);
  EXPECT_EQ(policy.net().gradients()[p.size() - 1], 0.0f);
}

}  // namespace
}  // namespace copac::rl
