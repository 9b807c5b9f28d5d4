#include "copac/lm_fit.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "copac/brain_model.h"

namespace copac {
namespace {

// A smooth two-output brain of (obs, stim), in [-1, 1] units.
void TrueBrain(const double* x, double* y) {
  y[0] = std::tanh(0.8 * x[0] - 0.5 * x[1] + 0.3 * x[2] - 0.2 * x[3]);
  y[1] = std::tanh(0.4 * x[1] * x[2] + 0.1 * x[3]);
}

// f_hat's architecture at small widths, ReLU hidden and tanh out
nn::Mlp SmallNet(uint64_t seed) {
  nn::Mlp net(nn::StackedMlp(4, {12, 6}, 2, nn::Activation::kRelu, nn::Activation::kTanh));
  std::mt19937_64 init(seed);
  net.InitUniform(init);
  return net;
}

TEST(MlpLeastSquares, JacobianMatchesFiniteDifferences) {
  nn::Mlp net = SmallNet(1);
  const long params = net.parameters().size();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<float> u(-2, 2);
  nn::Matrix x(3, 4), t(3, 2);
  for (long i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
  for (long i = 0; i < t.size(); ++i) t.data()[i] = 0.5f * u(rng);
  std::vector<double> theta(net.parameters().data(), net.parameters().data() + params);
  MlpLeastSquares ls(net, theta.data(), x, t);
  ls.PrepareForEvaluation(true, true);
  for (long row = 0; row < 3; ++row) {
    std::vector<double> r(2), jac(2 * params), up(2), down(2);
    ls.PrepareForEvaluation(true, true);
    ls.Residual(row, r.data(), jac.data());
    int checked = 0, kinks = 0;
    for (long p = 0; p < params; ++p) {
      const double h = 1e-2, saved = theta[p];
      theta[p] = saved + h;
      ls.PrepareForEvaluation(false, true);
      ls.Residual(row, up.data(), nullptr);
      theta[p] = saved - h;
      ls.PrepareForEvaluation(false, true);
      ls.Residual(row, down.data(), nullptr);
      theta[p] = saved;
      for (int j = 0; j < 2; ++j) {
        const double forward = (up[j] - r[j]) / h, backward = (r[j] - down[j]) / h, fd = (up[j] - down[j]) / (2 * h);
        // a step that crosses a ReLU's kink shows as one-sided slopes that disagree; skip those
        if (std::abs(forward - backward) > 5e-3 + 0.05 * std::abs(fd)) {
          ++kinks;
          continue;
        }
        EXPECT_NEAR(jac[j * params + p], fd, 2e-3 + 0.02 * std::abs(fd))
            << "row " << row << " param " << p << " output " << j;
        checked += jac[j * params + p] != 0.0;
      }
    }
    EXPECT_LE(kinks, params / 20) << "too few smooth points to check";
    EXPECT_GT(checked, params / 4) << "a Jacobian of mostly zeros checks little";
  }
}

struct Data {
  std::vector<float> in, out;
  long rows = 0;
  explicit Data(long n, uint64_t seed) : rows(n) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), noise(-0.02, 0.02);
    for (long i = 0; i < n; ++i) {
      double x[4] = {u(rng), u(rng), 3 * u(rng), 3 * u(rng)}, y[2];
      TrueBrain(x, y);
      for (double v : x) in.push_back(static_cast<float>(v));
      for (double v : y) out.push_back(static_cast<float>(v + noise(rng)));
    }
  }
};

double Error(nn::Mlp& net, const Data& d) {
  nn::Matrix x = Eigen::Map<const nn::Matrix>(d.in.data(), d.rows, 4);
  nn::Matrix t = Eigen::Map<const nn::Matrix>(d.out.data(), d.rows, 2);
  return (net.Forward(x) - t).squaredNorm() / t.size();
}

TEST(FitLevenbergMarquardt, LowersHeldOutErrorAndKeepsItsBest) {
  nn::Mlp net = SmallNet(3);
  const Data train(400, 4), test(400, 5);
  const double before = Error(net, test);
  copac::Rng rng(6);
  const LmFitReport report =
      FitLevenbergMarquardt(net, train.in.data(), train.out.data(), train.rows, LmFitSettings{}, rng);
  EXPECT_GT(report.iterations, 0);
  EXPECT_LT(report.holdout_loss, 0.3 * report.start_holdout_loss) << report.termination;
  const double after = Error(net, test);
  EXPECT_LT(after, 0.3 * before) << "fresh data: " << before << " -> " << after;
  // a warm start from the fitted weights cannot leave them worse on its held-out rows
  const LmFitReport again =
      FitLevenbergMarquardt(net, train.in.data(), train.out.data(), train.rows, LmFitSettings{}, rng);
  EXPECT_LE(again.holdout_loss, again.start_holdout_loss);
}

TEST(FitLevenbergMarquardt, ReportsAnUnconvergedSolveAndRejectsBadInput) {
  nn::Mlp net = SmallNet(7);
  const Data train(100, 8);
  copac::Rng rng(9);
  LmFitSettings one;
  one.max_iterations = 1;
  one.holdout = 0.0;
  const double before = Error(net, train);
  const LmFitReport report = FitLevenbergMarquardt(net, train.in.data(), train.out.data(), train.rows, one, rng);
  EXPECT_FALSE(report.converged) << report.termination;
  EXPECT_LE(Error(net, train), before);  // LM accepts only steps that lower the training error
  EXPECT_THROW(FitLevenbergMarquardt(net, train.in.data(), train.out.data(), 0, one, rng), std::invalid_argument);
  one.holdout = 1.0;
  EXPECT_THROW(FitLevenbergMarquardt(net, train.in.data(), train.out.data(), 10, one, rng), std::invalid_argument);
}

TEST(BrainModel, FitsWithEitherFitterAndNamesThem) {
  EXPECT_EQ(ParseBrainModelFitter("adam"), BrainModelFitter::kAdam);
  EXPECT_EQ(ParseBrainModelFitter("lm"), BrainModelFitter::kLm);
  try {
    ParseBrainModelFitter("sgd");
    FAIL() << "sgd is not a fitter";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    for (const char* name : {"'adam'", "'lm'", "'sgd'"}) EXPECT_NE(message.find(name), std::string::npos) << message;
  }
  BrainModelSettings settings;
  settings.fitter = BrainModelFitter::kLm;
  BrainModel model(2, 2, {-2.0}, {2.0}, settings, 1);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> obs_u(-1, 1), stim_u(-5, 5);
  for (int i = 0; i < 500; ++i) {
    const double obs[2] = {obs_u(rng), obs_u(rng)}, stim[2] = {stim_u(rng), stim_u(rng)};
    const double a = 2.0 * std::tanh(0.8 * obs[0] - 0.5 * obs[1] + 0.3 * stim[0] - 0.2 * stim[1]);
    model.Add(obs, stim, &a);
  }
  const FitReport report = model.Fit();
  EXPECT_LT(report.loss, 5e-3);
  EXPECT_EQ(report.epochs, model.last_lm_report().iterations);
  EXPECT_LT(model.last_lm_report().holdout_loss, 5e-3);
}

}  // namespace
}  // namespace copac
