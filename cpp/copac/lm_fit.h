// f_hat fitted as a nonlinear least-squares problem with Ceres' Levenberg-Marquardt (the optional
// `lm` fitter of docs/spec.md §5; Adam's minibatch schedule stays the default). Every kept
// transition but a held-out share is one residual block (its act_dim output errors) whose Jacobian
// in the network's parameters comes from the MLP's own backward pass, one seeded pass per output
// over the whole batch. The fit starts from the current weights (warm start), watches the
// held-out error after every LM iteration, stops after `patience` iterations without improvement
// and keeps the weights with the lowest held-out error seen, the start among them, so it never
// leaves f_hat worse on held-out data than it found it.
//
// Cost: Ceres keeps the full Jacobian, (transitions x act_dim) x parameters doubles (2,500
// elbow transitions x 6 outputs x 4,062 parameters = 0.5 GB), and solves each step inexactly
// by conjugate gradients on the normal equations. Allocates freely; it runs between episodes'
// steps, not per step.
#pragma once

#include <string>
#include <vector>

#include <ceres/evaluation_callback.h>

#include "copac/minibatch_fit.h"
#include "nn/mlp.h"
#include "base/random.h"

namespace copac {

struct LmFitSettings {
  int max_iterations = 20;     // LM iterations per fit
  int linear_iterations = 10;  // conjugate-gradient iterations per LM step (inexact step)
  double holdout = 0.2;        // share of transitions held out for the early stop
  int patience = 3;            // LM iterations without a held-out improvement before stopping
  int min_holdout = 5;         // below this many held-out transitions the fit runs without early stop
  void Validate() const;       // throws std::invalid_argument naming the field
};

struct LmFitReport {
  int iterations = 0;
  double start_holdout_loss = 0.0;  // mean squared error per output, held-out rows, before
  double holdout_loss = 0.0;        // ... after (the kept weights)
  double train_loss = 0.0;          // mean squared error per output, training rows, after
  bool converged = true;            // false when Ceres ended on NO_CONVERGENCE or FAILURE
  std::string termination;          // Ceres' message
};

// The least-squares view of a network on a batch: at Ceres' current evaluation point (the doubles at
// `theta`, copied into `net`'s parameters), every row's residuals y(x) - target and their Jacobian
// in the parameters. Ceres calls PrepareForEvaluation before it evaluates any residual block at a
// point, so one batched forward pass and one backward pass per output serve every row; a row's
// Jacobian is then outer products of the layers' backward deltas with their inputs.
class MlpLeastSquares : public ceres::EvaluationCallback {
 public:
  // net: written at each new point; theta: net.parameters().size() doubles, owned by the caller.
  MlpLeastSquares(nn::Mlp& net, const double* theta, nn::Matrix inputs, nn::Matrix targets);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  // Row `row`'s residuals (output_size) and, if `jacobian`, their Jacobian (output_size x
  // parameters, row-major), at the last prepared point.
  void Residual(long row, double* residuals, double* jacobian) const;
  long rows() const { return inputs_.rows(); }
  double MeanSquaredError() const;  // per output, over the rows, at the last prepared point

 private:
  nn::Mlp& net_;
  const double* theta_;
  nn::Matrix inputs_, targets_, residuals_, seed_;
  nn::MlpWorkspace ws_;
  std::vector<std::vector<nn::Matrix>> deltas_;  // [output][layer], rows x width
  std::vector<long> weight_offset_, bias_offset_;
  bool evaluated_ = false, have_jacobians_ = false;
};

// Fits `net` to rows of row-major `inputs` (rows x net.input_size()) and `targets`
// (rows x net.output_size()); the held-out rows are drawn with `rng`. Throws std::invalid_argument
// without rows or on mismatched sizes.
LmFitReport FitLevenbergMarquardt(nn::Mlp& net, const float* inputs, const float* targets, long rows,
                                  const LmFitSettings& settings, copac::Rng& rng);

}  // namespace copac
