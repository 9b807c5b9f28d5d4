#include "copac/lm_fit.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>

namespace copac {

MlpLeastSquares::MlpLeastSquares(nn::Mlp& net, const double* theta, nn::Matrix inputs, nn::Matrix targets)
    : net_(net), theta_(theta), inputs_(std::move(inputs)), targets_(std::move(targets)), deltas_(net.output_size()) {
  const float* base = net.parameters().data();
  for (int l = 0; l < net.num_layers(); ++l) {
    weight_offset_.push_back(net.weight(l).data() - base);
    bias_offset_.push_back(net.bias(l).data() - base);
  }
}

void MlpLeastSquares::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  if (new_evaluation_point || !evaluated_) {
    nn::Vector& p = net_.parameters();
    for (long i = 0; i < p.size(); ++i) p[i] = static_cast<float>(theta_[i]);
    residuals_ = net_.Forward(inputs_, ws_) - targets_;
    evaluated_ = true;
    have_jacobians_ = false;
  }
  if (evaluate_jacobians && !have_jacobians_) {
    // one backward pass per output, seeded with 1 on that output for every row: the layers'
    // dy_j/dz_l, per row
    for (int j = 0; j < net_.output_size(); ++j) {
      seed_ = nn::Matrix::Zero(inputs_.rows(), net_.output_size());
      seed_.col(j).setOnes();
      net_.InputGradient(seed_, ws_);
      deltas_[j].assign(ws_.delta.begin(), ws_.delta.end());
    }
    have_jacobians_ = true;
  }
}

void MlpLeastSquares::Residual(long row, double* residuals, double* jacobian) const {
  const int outputs = net_.output_size();
  const long params = net_.parameters().size();
  for (int j = 0; j < outputs; ++j) residuals[j] = residuals_(row, j);
  if (!jacobian) return;
  for (int j = 0; j < outputs; ++j) {
    double* out = jacobian + j * params;
    for (int l = 0; l < net_.num_layers(); ++l) {
      // dy_j/dW_l = delta_l (outer) layer input, dy_j/db_l = delta_l, for this row
      const nn::Matrix& delta = deltas_[j][l];
      const nn::Matrix& in = l == 0 ? ws_.input : ws_.a[l - 1];
      const long width = delta.cols(), fan_in = in.cols();
      for (long o = 0; o < width; ++o) {
        const double d = delta(row, o);
        double* w = out + weight_offset_[l] + o * fan_in;
        for (long k = 0; k < fan_in; ++k) w[k] = d * in(row, k);
        out[bias_offset_[l] + o] = d;
      }
    }
  }
}

double MlpLeastSquares::MeanSquaredError() const {
  return residuals_.squaredNorm() / static_cast<double>(residuals_.size());
}

namespace {

class TransitionResidual : public ceres::CostFunction {
 public:
  TransitionResidual(const MlpLeastSquares& cache, long row, int outputs, int params) : cache_(cache), row_(row) {
    set_num_residuals(outputs);
    mutable_parameter_block_sizes()->push_back(params);
  }
  bool Evaluate(double const* const* /*parameters: read through the cache*/, double* residuals,
                double** jacobians) const override {
    cache_.Residual(row_, residuals, jacobians ? jacobians[0] : nullptr);
    return true;
  }

 private:
  const MlpLeastSquares& cache_;
  long row_;
};

double HoldoutError(nn::Mlp& net, const double* theta, const nn::Matrix& inputs, const nn::Matrix& targets,
                    nn::MlpWorkspace& ws) {
  nn::Vector& p = net.parameters();
  for (long i = 0; i < p.size(); ++i) p[i] = static_cast<float>(theta[i]);
  return (net.Forward(inputs, ws) - targets).squaredNorm() / static_cast<double>(targets.size());
}

// After every LM iteration (Ceres has written the accepted parameters back): the held-out error,
// the best weights so far, and the early stop.
class EarlyStop : public ceres::IterationCallback {
 public:
  EarlyStop(nn::Mlp& scratch, const std::vector<double>& theta, const nn::Matrix& inputs, const nn::Matrix& targets,
            int patience, double start_error)
      : scratch_(scratch),
        theta_(theta),
        inputs_(inputs),
        targets_(targets),
        patience_(patience),
        best_error_(start_error),
        best_theta_(theta) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (summary.iteration == 0 || !summary.step_is_successful) return ceres::SOLVER_CONTINUE;
    const double error = HoldoutError(scratch_, theta_.data(), inputs_, targets_, ws_);
    if (error < best_error_) {
      best_error_ = error;
      best_theta_ = theta_;
      stale_ = 0;
    } else if (++stale_ >= patience_) {
      stopped_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  double best_error() const { return best_error_; }
  const std::vector<double>& best_theta() const { return best_theta_; }
  bool stopped() const { return stopped_; }

 private:
  nn::Mlp& scratch_;
  const std::vector<double>& theta_;
  const nn::Matrix &inputs_, &targets_;
  int patience_, stale_ = 0;
  double best_error_;
  std::vector<double> best_theta_;
  nn::MlpWorkspace ws_;
  bool stopped_ = false;
};

nn::Matrix Rows(const float* data, int cols, const std::vector<long>& rows) {
  nn::Matrix m(static_cast<long>(rows.size()), cols);
  for (size_t r = 0; r < rows.size(); ++r) std::copy_n(data + rows[r] * cols, cols, &m(static_cast<long>(r), 0));
  return m;
}

}  // namespace

void LmFitSettings::Validate() const {
  auto fail = [](const char* field, const char* expected) {
    throw std::invalid_argument(std::string("LmFitSettings.") + field + " should be " + expected);
  };
  if (max_iterations < 1) fail("max_iterations", ">= 1");
  if (linear_iterations < 1) fail("linear_iterations", ">= 1");
  if (!(holdout >= 0 && holdout < 1)) fail("holdout", "in [0, 1)");
  if (patience < 1) fail("patience", ">= 1");
  if (min_holdout < 1) fail("min_holdout", ">= 1");
}

LmFitReport FitLevenbergMarquardt(nn::Mlp& net, const float* inputs, const float* targets, long rows,
                                  const LmFitSettings& settings, copac::Rng& rng) {
  settings.Validate();
  if (rows < 1) throw std::invalid_argument("FitLevenbergMarquardt needs rows >= 1, got " + std::to_string(rows));
  const int in = net.input_size(), outputs = net.output_size();
  const int params = static_cast<int>(net.parameters().size());

  // the held-out rows: a uniform share, drawn afresh each fit
  std::vector<long> order(rows);
  std::iota(order.begin(), order.end(), 0);
  for (long i = rows - 1; i > 0; --i) std::swap(order[i], order[copac::UniformIndex(rng, i + 1)]);
  long held = static_cast<long>(std::floor(settings.holdout * rows));
  if (held < settings.min_holdout || rows - held < 1) held = 0;
  const std::vector<long> train(order.begin() + held, order.end()), holdout(order.begin(), order.begin() + held);

  std::vector<double> theta(net.parameters().data(), net.parameters().data() + params);
  const std::vector<double> start = theta;
  MlpLeastSquares cache(net, theta.data(), Rows(inputs, in, train), Rows(targets, outputs, train));
  const nn::Matrix holdout_in = Rows(inputs, in, holdout), holdout_target = Rows(targets, outputs, holdout);
  nn::Mlp scratch = net;
  nn::MlpWorkspace ws;
  LmFitReport report;
  report.start_holdout_loss = held > 0 ? HoldoutError(scratch, theta.data(), holdout_in, holdout_target, ws) : 0.0;

  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback = &cache;
  ceres::Problem problem(problem_options);
  for (long r = 0; r < cache.rows(); ++r) {
    problem.AddResidualBlock(new TransitionResidual(cache, r, outputs, params), nullptr, theta.data());
  }

  ceres::Solver::Options options;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // the Jacobian is dense in every parameter: a direct solve of the normal equations (parameters^2
  // per row) costs far more than a few conjugate-gradient products with J and J^T, and LM tolerates
  // an inexact step; the block-Jacobi preconditioner would itself be the full J^T J
  options.linear_solver_type = ceres::CGNR;
  options.preconditioner_type = ceres::IDENTITY;
  options.max_linear_solver_iterations = settings.linear_iterations;
  options.min_linear_solver_iterations = 1;
  options.max_num_iterations = settings.max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.update_state_every_iteration = true;  // the early stop reads the accepted weights
  std::unique_ptr<EarlyStop> stop;
  if (held > 0) {
    stop = std::make_unique<EarlyStop>(scratch, theta, holdout_in, holdout_target, settings.patience,
                                       report.start_holdout_loss);
    options.callbacks.push_back(stop.get());
  }
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.termination = summary.message;
  report.converged = summary.termination_type == ceres::CONVERGENCE || summary.termination_type == ceres::USER_SUCCESS;
  if (stop) {
    theta = stop->best_theta();  // the held-out best, possibly the start
    report.holdout_loss = stop->best_error();
  } else if (!summary.IsSolutionUsable()) {
    theta = start;
  }
  // Ceres only accepts steps that lower the training cost, so without a held-out set the final
  // weights are no worse on the training rows than the start.
  nn::Vector& p = net.parameters();
  for (int i = 0; i < params; ++i) p[i] = static_cast<float>(theta[i]);
  nn::MlpWorkspace train_ws;
  report.train_loss = HoldoutError(net, theta.data(), Rows(inputs, in, train), Rows(targets, outputs, train), train_ws);
  return report;
}

}  // namespace copac
