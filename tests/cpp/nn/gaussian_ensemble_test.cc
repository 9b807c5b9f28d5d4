#include "nn/gaussian_ensemble.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "nn/mlp.h"
#include "support/alloc_counter.h"
#include "support/random_matrix.h"

namespace copac::nn {
namespace {

double Softplus(double x) { return std::max(x, 0.0) + std::log1p(std::exp(-std::fabs(x))); }

GaussianEnsembleSettings Shape(int members, int in, std::vector<int> hidden, int out) {
  GaussianEnsembleSettings s;
  s.members = members;
  s.input_size = in;
  s.hidden = std::move(hidden);
  s.output_size = out;
  return s;
}

// The NLL's gradient (through the soft clamp, the bounds' penalty, SiLU and every member's
// layers, with an empty group) against central differences of the loss.
TEST(GaussianEnsemble, NllGradientMatchesFiniteDifferences) {
  GaussianEnsemble net(Shape(3, 4, {8, 8}, 3));
  std::mt19937_64 rng(5);
  net.Init(rng);
  // bounds close enough that both clamps bend the raw log-variance
  net.max_logvar() << 0.3f, 0.5f, 0.1f;
  net.min_logvar() << -1.0f, -0.5f, -2.0f;
  net.SetInputNormalisation(RowVector::Constant(4, 0.2f), RowVector::Constant(4, 0.7f));
  // larger output-layer weights spread the raw log-variance across the clamp
  for (int e = 0; e < 3; ++e) net.weight(e, 2) *= 4.0f;
  const Matrix x = RandomMatrix(9, 4, rng), y = RandomMatrix(9, 3, rng);
  const std::vector<int> offsets = {0, 4, 4, 9};  // member 1 has no rows
  EnsembleWorkspace ws;
  net.Reserve(ws, 9);
  net.Forward(x, offsets, ws);
  net.NllLoss(y, ws, true);
  const Vector analytic = net.gradients();
  auto loss = [&]() {
    net.Forward(x, offsets, ws);
    return net.NllLoss(y, ws, false);
  };
  const float h = 2e-3f;
  int checked = 0, nonzero = 0;
  for (Eigen::Index p = 0; p < net.parameters().size(); ++p) {
    const float saved = net.parameters()[p];
    net.parameters()[p] = saved + h;
    const double up = loss();
    net.parameters()[p] = saved - h;
    const double down = loss();
    net.parameters()[p] = saved;
    const double fd = (up - down) / (2.0 * h);
    EXPECT_NEAR(analytic[p], fd, 2e-3 + 2e-2 * std::fabs(fd)) << "parameter " << p;
    ++checked;
    if (std::fabs(analytic[p]) > 1e-4) ++nonzero;
  }
  EXPECT_EQ(checked, net.parameters().size());
  EXPECT_GT(nonzero, checked / 2);  // the check is not of zeros
  // member 1 had no rows: its gradient is exactly zero
  const long stride1 = 8 * 4 + 8;
  EXPECT_EQ(analytic.segment(stride1, stride1).cwiseAbs().maxCoeff(), 0.0f);
}

// The batched pass over grouped rows equals each member run alone: through the ensemble with
// only its group (the same products at the same shapes; to a few float roundings, not bitwise:
// Eigen computes the SiLU's exp in vector packets and the elements before the first aligned
// packet one by one, and where that boundary falls depends on the group's row offset on AVX-512)
// and through an nn::Mlp holding its weights (to float rounding), with the soft clamp written out here.
TEST(GaussianEnsemble, BatchedForwardEqualsEachMemberAlone) {
  const int m = 7, in = 5, d = 4;
  GaussianEnsemble net(Shape(m, in, {200, 200, 200, 200}, d));
  std::mt19937_64 rng(11);
  net.Init(rng);
  const RowVector mean = RandomMatrix(1, in, rng);
  const RowVector sd = RandomMatrix(1, in, rng).cwiseAbs().array() + 0.5f;
  net.SetInputNormalisation(mean, sd);
  const std::vector<int> offsets = {0, 30, 31, 31, 90, 150, 220, 256};  // uneven, one empty group
  const Matrix x = RandomMatrix(256, in, rng, 2.0f);
  EnsembleWorkspace ws, alone;
  net.Reserve(ws, 256);
  net.Reserve(alone, 256);
  net.Forward(x, offsets, ws);
  for (int e = 0; e < m; ++e) {
    const int begin = offsets[e], rows = offsets[e + 1] - begin;
    if (rows == 0) continue;
    std::vector<int> only(m + 1, 0);
    for (int k = e + 1; k <= m; ++k) only[k] = rows;
    const Matrix xe = x.middleRows(begin, rows);
    net.Forward(xe, only, alone);
    const Matrix mean_alone = alone.mean.topRows(rows), logvar_alone = alone.logvar.topRows(rows);
    EXPECT_LE((mean_alone - ws.mean.middleRows(begin, rows)).cwiseAbs().maxCoeff(),
              1e-6f * (1.0f + mean_alone.cwiseAbs().maxCoeff()))
        << "member " << e;
    EXPECT_LE((logvar_alone - ws.logvar.middleRows(begin, rows)).cwiseAbs().maxCoeff(),
              1e-6f * (1.0f + logvar_alone.cwiseAbs().maxCoeff()))
        << "member " << e;

    Mlp mlp(StackedMlp(in, {200, 200, 200, 200}, 2 * d, Activation::kSilu, Activation::kIdentity));
    for (int l = 0; l < 5; ++l) {
      mlp.weight(l) = net.weight(e, l);
      mlp.bias(l) = net.bias(e, l);
    }
    const Matrix normalised = (xe.rowwise() - mean).array().rowwise() / sd.array();
    const Matrix out = mlp.Forward(normalised);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < d; ++j) {
        EXPECT_NEAR(ws.mean(begin + i, j), out(i, j), 1e-4 * (1 + std::fabs(out(i, j))));
        const double hi = net.max_logvar()[j], lo = net.min_logvar()[j];
        const double upper = hi - Softplus(hi - out(i, d + j));
        EXPECT_NEAR(ws.logvar(begin + i, j), lo + Softplus(upper - lo), 1e-4);
      }
    }
  }
}

TEST(GaussianEnsemble, ForwardAndBackwardDoNotAllocate) {
  GaussianEnsemble net(Shape(7, 5, {200, 200, 200, 200}, 4));
  std::mt19937_64 rng(2);
  net.Init(rng);
  EnsembleWorkspace ws;
  net.Reserve(ws, 7 * 256);
  const Matrix x = RandomMatrix(7 * 256, 5, rng), y = RandomMatrix(7 * 256, 4, rng);
  std::vector<int> full(8), partial = {0, 100, 100, 250, 400, 400, 401, 600};
  for (int e = 0; e <= 7; ++e) full[e] = 256 * e;
  net.Forward(x, full, ws);
  net.NllLoss(y, ws, true);
  testing::AllocationCounter counter;
  net.Forward(x, full, ws);
  net.NllLoss(y, ws, true);
  net.Forward(x, partial, ws);  // fewer rows in the same workspace
  net.NllLoss(y, ws, true);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(GaussianEnsemble, RejectsBadOffsetsAndSettings) {
  GaussianEnsemble net(Shape(2, 3, {4}, 2));
  EnsembleWorkspace ws;
  net.Reserve(ws, 10);
  const Matrix x = Matrix::Zero(20, 3);
  EXPECT_THROW(net.Forward(x, {0, 5}, ws), std::invalid_argument);                      // too few offsets
  EXPECT_THROW(net.Forward(x, {0, 5, 3}, ws), std::invalid_argument);                   // descending
  EXPECT_THROW(net.Forward(x, {0, 5, 20}, ws), std::invalid_argument);                  // beyond Reserve
  EXPECT_THROW(net.Forward(Matrix::Zero(4, 3), {0, 2, 6}, ws), std::invalid_argument);  // too few rows
  GaussianEnsembleSettings s = Shape(2, 3, {4}, 2);
  s.init_min_logvar = 1.0f;
  try {
    GaussianEnsemble bad(s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("init_min_logvar"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace copac::nn
