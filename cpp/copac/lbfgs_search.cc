#include "copac/lbfgs_search.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "copac/gradient_search.h"

namespace copac {
namespace {

// -J(amplitude * tanh(u)) and its gradient in u, for Ceres (which minimises). It remembers the best
// point it has evaluated, so a solve that ends badly still hands back what it found.
class NegatedObjective : public ceres::FirstOrderFunction {
 public:
  NegatedObjective(StimObjective& objective, double amplitude, const nn::Mlp& f_hat, const nn::Mlp& q1,
                   const nn::Mlp& q2)
      : objective_(objective),
        amplitude_(amplitude),
        f_hat_(f_hat),
        q1_(q1),
        q2_(q2),
        c_(1, objective.stim_dim()),
        best_c_(objective.stim_dim()) {}

  bool Evaluate(const double* u, double* cost, double* gradient) const override {
    const int d = NumParameters();
    for (int k = 0; k < d; ++k) c_(0, k) = static_cast<float>(amplitude_ * std::tanh(u[k]));
    objective_.Evaluate(c_, f_hat_, q1_, q2_, gradient != nullptr);
    const double value = objective_.value()[0];
    if (!std::isfinite(value)) return false;  // Ceres shortens the step
    if (value > best_value_) {
      best_value_ = value;
      for (int k = 0; k < d; ++k) best_c_[k] = c_(0, k);
    }
    *cost = -value;
    if (gradient) {
      for (int k = 0; k < d; ++k) {
        const double t = std::tanh(u[k]);
        gradient[k] = -objective_.gradient()(0, k) * amplitude_ * (1.0 - t * t);
      }
    }
    return true;
  }
  int NumParameters() const override { return objective_.stim_dim(); }

  double best_value() const { return best_value_; }
  const std::vector<double>& best_c() const { return best_c_; }

 private:
  StimObjective& objective_;
  double amplitude_;
  const nn::Mlp &f_hat_, &q1_, &q2_;
  mutable nn::Matrix c_;
  mutable double best_value_ = -INFINITY;
  mutable std::vector<double> best_c_;
};

}  // namespace

void LbfgsSearchSettings::Validate() const {
  auto fail = [](const char* field, const char* expected) {
    throw std::invalid_argument(std::string("LbfgsSearchSettings.") + field + " should be " + expected);
  };
  if (screen < 1) fail("screen", ">= 1");
  if (starts < 1 || starts > screen) fail("starts", "between 1 and screen");
  if (max_iterations < 1) fail("max_iterations", ">= 1");
  if (memory < 1) fail("memory", ">= 1");
  if (!(function_tolerance > 0)) fail("function_tolerance", "positive");
}

LbfgsSearch::LbfgsSearch(int obs_dim, int stim_dim, double amplitude, LbfgsSearchSettings settings)
    : amplitude_(amplitude),
      settings_((settings.Validate(), settings)),
      screen_(obs_dim, stim_dim, settings.screen),
      one_(obs_dim, stim_dim, 1) {
  if (!(amplitude > 0)) throw std::invalid_argument("LbfgsSearch needs amplitude > 0");
  screen_points_ = ScreeningPoints(settings_.screen, stim_dim, amplitude, settings_.seed);
  order_.resize(settings_.screen);
}

LbfgsSearch::~LbfgsSearch() = default;

double LbfgsSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                           double* stim) {
  screen_.CheckNetworks(f_hat, q1, q2);
  const int n = settings_.starts, d = stim_dim();
  screen_.SetState(obs, f_hat);
  one_.SetState(obs, f_hat);
  screen_.Evaluate(screen_points_, f_hat, q1, q2, /*gradient=*/false);
  const nn::Vector& sv = screen_.value();
  std::iota(order_.begin(), order_.end(), 0);
  auto key = [&](int i) { return std::isnan(sv[i]) ? -INFINITY : sv[i]; };  // NaN never wins
  std::partial_sort(order_.begin(), order_.begin() + n, order_.end(), [&](int a, int b) { return key(a) > key(b); });
  double best = key(order_[0]);
  for (int k = 0; k < d; ++k) stim[k] = screen_points_(order_[0], k);

  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_lbfgs_rank = settings_.memory;
  options.max_num_iterations = settings_.max_iterations;
  options.function_tolerance = settings_.function_tolerance;
  // J is evaluated in float: gradients below ~1e-6 of a unit-scale objective are rounding noise
  options.gradient_tolerance = 1e-6;
  options.parameter_tolerance = 1e-8;
  options.logging_type = ceres::SILENT;
  // the problem owns its function; keep a view for the best point seen
  auto* function = new NegatedObjective(one_, amplitude_, f_hat, q1, q2);
  ceres::GradientProblem problem(function);
  std::vector<double> u(d);
  for (int i = 0; i < n; ++i) {
    // the start in u; a screening point on the box's edge moves just inside it
    for (int k = 0; k < d; ++k) {
      u[k] = std::atanh(std::clamp(screen_points_(order_[i], k) / amplitude_, -0.999, 0.999));
    }
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, u.data(), &summary);
    ++counters_.solves;
    if (summary.termination_type != ceres::CONVERGENCE) ++counters_.not_converged;
  }
  if (function->best_value() > best) {
    best = function->best_value();
    for (int k = 0; k < d; ++k) stim[k] = function->best_c()[k];
  }
  return best;
}

}  // namespace copac
