// An ensemble of Gaussian MLPs (PETS / MBPO's probabilistic dynamics model): E members of the
// same shape, each mapping a normalised input to the mean and the log-variance of a diagonal
// Gaussian over D outputs. The log-variance is soft-clamped between learned bounds shared by the
// members (Chua et al. 2018, appendix A.1; mbrl-lib's GaussianMLP):
//   lv = max_lv - softplus(max_lv - raw);  lv = min_lv + softplus(lv - min_lv)
// and trained with the Gaussian NLL plus bound_weight * (sum(max_lv) - sum(min_lv)).
//
// The members run as batched products: a batch is one row-major matrix whose rows are grouped by
// member (group e = rows [offsets[e], offsets[e+1])), and each layer runs every member's product
// over its contiguous block before the next layer, with the elementwise work over the whole
// batch at once. A group may be empty (a member that is not used, such as a non-elite in a
// rollout). Forward, loss and backward allocate nothing once a workspace holds the largest batch.
#pragma once

#include <random>
#include <vector>

#include "nn/activation.h"
#include "nn/adam.h"
#include "nn/types.h"

namespace copac::nn {

struct GaussianEnsembleSettings {
  int members = 7;
  int input_size = 1;
  int output_size = 1;  // D: the Gaussian's dimension
  std::vector<int> hidden = {200, 200, 200, 200};
  Activation hidden_activation = Activation::kSilu;
  float init_max_logvar = 0.5f;  // mbrl-lib's and PETS' initial bounds
  float init_min_logvar = -10.0f;
  float bound_weight = 0.01f;  // weight of the bounds' penalty in the loss
  void Validate() const;
};

// Caches of one forward pass (and the backward scratch), sized for up to `capacity` rows.
struct EnsembleWorkspace {
  int rows = 0;                       // rows of the last forward pass
  std::vector<int> offsets;           // members + 1 group boundaries of the last forward pass
  Matrix input;                       // normalised input
  std::vector<Matrix> z, a;           // per layer: pre-activation and activation (a.back(): raw output)
  Matrix mean, logvar;                // rows x D
  Matrix dlogvar_draw;                // rows x D: d lv / d raw (for backward)
  Matrix dlogvar_dmax, dlogvar_dmin;  // rows x D: d lv / d max_lv, d lv / d min_lv
  std::vector<Matrix> delta;          // per layer: dL/dz
};

class GaussianEnsemble {
 public:
  explicit GaussianEnsemble(GaussianEnsembleSettings settings);

  // Every member's layers ~ U(-1/sqrt(in), 1/sqrt(in)) (PyTorch's nn.Linear default) and the
  // log-variance bounds at their initial values.
  void Init(std::mt19937_64& rng);

  // The input normalisation applied inside Forward: (x - mean) / std, where std < 1e-12 counts as 1.
  void SetInputNormalisation(const Eigen::Ref<const RowVector>& mean, const Eigen::Ref<const RowVector>& std);

  // Sizes `ws` for up to `capacity` rows (the only call that allocates).
  void Reserve(EnsembleWorkspace& ws, int capacity) const;

  // x: at least offsets[members] rows x input_size (unnormalised), grouped by member as above.
  // Leaves the mean and the bounded log-variance in ws.mean / ws.logvar (their first rows).
  // Throws std::invalid_argument if the offsets are not ascending from 0 or exceed the workspace.
  void Forward(const Eigen::Ref<const Matrix>& x, const std::vector<int>& offsets, EnsembleWorkspace& ws) const;

  // For the last forward pass and targets y (rows x D): returns the loss
  //   sum over members with rows of mean_{rows, D}[(mean - y)^2 exp(-lv) + lv]
  //   + bound_weight * (sum(max_lv) - sum(min_lv))
  // and, if `backward`, overwrites gradients() with its gradient.
  double NllLoss(const Eigen::Ref<const Matrix>& y, EnsembleWorkspace& ws, bool backward);

  // Mean squared error of the mean for member e's group of the last forward pass.
  double GroupMse(const Eigen::Ref<const Matrix>& y, const EnsembleWorkspace& ws, int e) const;

  int members() const { return settings_.members; }
  int input_size() const { return settings_.input_size; }
  int output_size() const { return settings_.output_size; }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  const GaussianEnsembleSettings& settings() const { return settings_; }
  // multiply-adds per row of one member's forward pass
  double MacsPerRow() const;

  // Every member's weights and biases, then max_lv (D), then min_lv (D), as one flat vector.
  Vector& parameters() { return params_; }
  const Vector& parameters() const { return params_; }
  const Vector& gradients() const { return grads_; }
  // Views of member e's layer: weight (out x in, row-major like PyTorch) and bias.
  Eigen::Map<Matrix> weight(int member, int layer);
  Eigen::Map<const Matrix> weight(int member, int layer) const;
  Eigen::Map<Vector> bias(int member, int layer);
  Eigen::Map<const Vector> bias(int member, int layer) const;
  Eigen::Map<RowVector> max_logvar() { return {params_.data() + bounds_offset_, settings_.output_size}; }
  Eigen::Map<RowVector> min_logvar() {
    return {params_.data() + bounds_offset_ + settings_.output_size, settings_.output_size};
  }
  Eigen::Map<const RowVector> max_logvar() const { return {params_.data() + bounds_offset_, settings_.output_size}; }
  Eigen::Map<const RowVector> min_logvar() const {
    return {params_.data() + bounds_offset_ + settings_.output_size, settings_.output_size};
  }
  const RowVector& input_mean() const { return input_mean_; }
  const RowVector& input_inv_std() const { return input_inv_std_; }

 private:
  long WeightOffset(int member, int layer) const { return layer_offset_[layer] + member * member_stride_[layer]; }
  void CheckOffsets(const std::vector<int>& offsets, const EnsembleWorkspace& ws) const;

  GaussianEnsembleSettings settings_;
  std::vector<int> sizes_;           // input, hidden..., 2 D
  std::vector<long> layer_offset_;   // per layer: where member 0's weight starts
  std::vector<long> member_stride_;  // per layer: out * in + out
  long bounds_offset_ = 0;
  Vector params_, grads_;
  RowVector input_mean_, input_inv_std_;
};

}  // namespace copac::nn
