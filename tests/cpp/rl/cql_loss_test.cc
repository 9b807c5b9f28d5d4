#include "rl/cql_loss.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "nn/mlp.h"

namespace copac::rl {
namespace {

constexpr int kBatch = 5;
constexpr int kSampled = 6;  // e.g. two per state from each of uniform, pi(s), pi(s')

struct Problem {
  Matrix x;            // critic inputs, (1 + K) B rows in cql_loss.h's order
  Vector log_density;  // K B
  Vector target;       // B
};

Problem MakeProblem(int in, std::mt19937_64& rng) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  Problem p;
  p.x = Matrix::NullaryExpr((1 + kSampled) * kBatch, in, [&] { return normal(rng); });
  p.log_density = Vector::NullaryExpr(kSampled * kBatch, [&] { return normal(rng); });
  p.target = Vector::NullaryExpr(kBatch, [&] { return normal(rng); });
  return p;
}

// The loss written the obvious way, in double.
double DirectLoss(const Matrix& q, const Vector& log_density, const Vector& target, double w, double t) {
  double td = 0, lse = 0, data = 0;
  for (int i = 0; i < kBatch; ++i) {
    td += std::pow(q(i, 0) - target[i], 2) / kBatch;
    data += q(i, 0) / kBatch;
    double sum = 0;
    for (int k = 0; k < kSampled; ++k) {
      sum += std::exp((q(kBatch + k * kBatch + i, 0) - log_density[k * kBatch + i]) / t);
    }
    lse += t * std::log(sum) / kBatch;
  }
  return td + w * (lse - data);
}

TEST(CqlLoss, ValueMatchesTheDefinition) {
  std::mt19937_64 rng(1);
  const Problem p = MakeProblem(1, rng);
  Matrix q = 3.0f * p.x;  // spread out, so that one sample does not dominate every softmax
  Matrix grad;
  for (float t : {1.0f, 0.5f}) {
    const CqlLossTerms terms = CqlCriticLoss(q, p.log_density, p.target, 1.0f, t, grad);
    EXPECT_NEAR(terms.total, DirectLoss(q, p.log_density, p.target, 1.0, t), 1e-5);
    EXPECT_NEAR(terms.total, terms.td + terms.logsumexp - terms.data_q, 1e-9);
  }
  // a large Q on one sample is not an overflow
  q(kBatch, 0) = 1e4f;
  const CqlLossTerms big = CqlCriticLoss(q, p.log_density, p.target, 1.0f, 1.0f, grad);
  EXPECT_TRUE(std::isfinite(big.total));
  EXPECT_TRUE(grad.allFinite());
}

TEST(CqlLoss, GradientInQMatchesFiniteDifferences) {
  std::mt19937_64 rng(2);
  const Problem p = MakeProblem(1, rng);
  Matrix q = p.x;
  Matrix grad, scratch;
  const float w = 0.7f, t = 0.8f;
  CqlCriticLoss(q, p.log_density, p.target, w, t, grad);
  const double h = 1e-3;
  for (long r = 0; r < q.rows(); ++r) {
    Matrix up = q, down = q;
    up(r, 0) += h;
    down(r, 0) -= h;
    // DirectLoss in double, so that the difference quotient is not float round-off
    const double fd =
        (DirectLoss(up, p.log_density, p.target, w, t) - DirectLoss(down, p.log_density, p.target, w, t)) /
        (static_cast<double>(up(r, 0)) - down(r, 0));
    EXPECT_NEAR(grad(r, 0), fd, 1e-4 + 1e-3 * std::fabs(fd)) << "row " << r;
  }
}

// Through a whole critic: the parameter gradient of Backward(dL/dq) against central differences of
// the loss in every parameter (tanh hidden units, so that the loss is smooth in the parameters).
TEST(CqlLoss, CriticParameterGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(3);
  const int in = 4;  // a 3-d state and a 1-d action
  nn::Mlp critic(nn::StackedMlp(in, {8, 8}, 1, nn::Activation::kTanh, nn::Activation::kIdentity));
  critic.InitUniform(rng);
  const Problem p = MakeProblem(in, rng);
  const float w = 1.0f, t = 1.0f;
  Matrix grad_q;
  nn::MlpWorkspace ws;
  CqlCriticLoss(critic.Forward(p.x, ws), p.log_density, p.target, w, t, grad_q);
  critic.Backward(grad_q, ws, /*input_grad=*/false);
  const Vector analytic = critic.gradients();
  const Vector theta = critic.parameters();
  auto loss_at = [&](const Vector& params) {
    critic.SetParameters(params);
    Matrix q = critic.Forward(p.x, ws);
    Matrix unused;
    return CqlCriticLoss(q, p.log_density, p.target, w, t, unused).total;
  };
  const float h = 1e-2f;
  int checked = 0;
  for (long j = 0; j < theta.size(); ++j) {
    Vector up = theta, down = theta;
    up[j] += h;
    down[j] -= h;
    const double fd = (loss_at(up) - loss_at(down)) / (static_cast<double>(up[j]) - down[j]);
    EXPECT_NEAR(analytic[j], fd, 2e-3 + 2e-2 * std::fabs(fd)) << "parameter " << j;
    ++checked;
  }
  EXPECT_EQ(checked, theta.size());
  EXPECT_GT(analytic.norm(), 1e-2);  // the check is not vacuous
}

TEST(CqlLoss, RejectsInconsistentShapes) {
  Matrix q = Matrix::Zero(7, 1), grad;
  Vector target = Vector::Zero(2), log_density = Vector::Zero(5);
  EXPECT_THROW(CqlCriticLoss(q, log_density, target, 1.0f, 1.0f, grad), std::invalid_argument);
  Matrix q2 = Matrix::Zero(6, 1);
  Vector ld2 = Vector::Zero(4);
  EXPECT_NO_THROW(CqlCriticLoss(q2, ld2, target, 1.0f, 1.0f, grad));
  EXPECT_THROW(CqlCriticLoss(q2, ld2, target, 1.0f, 0.0f, grad), std::invalid_argument);
}

}  // namespace
}  // namespace copac::rl
