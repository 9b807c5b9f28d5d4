#include "copac/brain_model.h"

#include <cmath>

#include <gtest/gtest.h>

#include "copac/grid_search.h"
#include "support/alloc_counter.h"

namespace copac {
namespace {

// A brain that is a smooth function of state and stimulation, in a [-2, 2] action box.
double TrueBrain(const double* obs, const double* stim) {
  return 2.0 * std::tanh(0.8 * obs[0] - 0.5 * obs[1] + 0.3 * stim[0] - 0.2 * stim[1]);
}

TEST(BrainModel, LearnsAKnownBrainAndStopsEarly) {
  BrainModel model(2, 2, {-2.0}, {2.0}, BrainModelSettings{}, 1);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> obs_u(-1, 1), stim_u(-5, 5);
  for (int i = 0; i < 1000; ++i) {
    const double obs[2] = {obs_u(rng), obs_u(rng)}, stim[2] = {stim_u(rng), stim_u(rng)};
    const double a = TrueBrain(obs, stim);
    model.Add(obs, stim, &a);
  }
  EXPECT_EQ(model.size(), 1000u);
  const FitReport report = model.Fit();
  EXPECT_LT(report.loss, 5e-3);
  EXPECT_LE(report.epochs, 75);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double obs[2] = {obs_u(rng), obs_u(rng)}, stim[2] = {stim_u(rng), stim_u(rng)};
    double unit;
    model.PredictUnit(obs, stim, &unit);
    worst = std::max(worst, std::abs(2.0 * unit - TrueBrain(obs, stim)));  // [-1, 1] -> [-2, 2]
  }
  EXPECT_LT(worst, 0.3);
}

TEST(BrainModel, RejectsBadDataAndFittingNothing) {
  BrainModel model(2, 2, {-1.0}, {1.0}, BrainModelSettings{}, 0);
  EXPECT_THROW(model.Fit(), std::logic_error);
  const double obs[2] = {0, std::nan("")}, stim[2] = {0, 0}, a = 0;
  EXPECT_THROW(model.Add(obs, stim, &a), std::invalid_argument);
  BrainModelSettings bad;
  bad.batch_size = 0;
  EXPECT_THROW(BrainModel(2, 2, {-1.0}, {1.0}, bad, 0), std::invalid_argument);
}

// f_hat(s, c) = tanh(0.1 c0) and Q(s, a) = a, both built from ReLU units kept in their linear
// range: the best stimulation is the grid's largest c0, and its value tanh(0.5).
TEST(GridSearch, FindsTheArgmaxOfAKnownObjective) {
  nn::Mlp f_hat(nn::MlpSettings{{3, 1, 1}, nn::Activation::kRelu, nn::Activation::kTanh});
  f_hat.parameters().setZero();
  f_hat.weight(0)(0, 1) = 1.0f;  // hidden = relu(c0 + 10)
  f_hat.bias(0)[0] = 10.0f;
  f_hat.weight(1)(0, 0) = 0.1f;  // out = tanh(0.1 (hidden - 10))
  f_hat.bias(1)[0] = -1.0f;
  nn::Mlp q(nn::MlpSettings{{2, 1, 1}});
  q.parameters().setZero();
  q.weight(0)(0, 1) = 1.0f;  // hidden = relu(a + 10)
  q.bias(0)[0] = 10.0f;
  q.weight(1)(0, 0) = 1.0f;  // Q = hidden - 10
  q.bias(1)[0] = -10.0f;
  GridSearch search(1, 2, 100, 5.0);
  EXPECT_EQ(search.candidates().rows(), 10000);
  const double obs[1] = {0.3};
  double stim[2];
  const double value = search.Argmax(obs, f_hat, q, q, stim);
  EXPECT_DOUBLE_EQ(stim[0], 5.0);
  EXPECT_NEAR(value, std::tanh(0.5), 1e-5);
  testing::AllocationCounter counter;
  search.Argmax(obs, f_hat, q, q, stim);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_THROW(GridSearch(1, 6, 100, 5.0), std::invalid_argument);  // 10^12 candidates
  nn::Mlp narrow(nn::MlpSettings{{2, 1, 1}});  // cannot read (obs, stim); a wider one reads a context
  EXPECT_THROW(search.Argmax(obs, narrow, q, q, stim), std::invalid_argument);
}

}  // namespace
}  // namespace copac
