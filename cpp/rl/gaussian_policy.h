// SAC's squashed Gaussian actor: an MLP obs -> hidden (ReLU) -> [mean, log_std] (2 x act_dim),
// log_std clamped to [-20, 2], action a = tanh(mean + std * eps) in [-1, 1]^act_dim.
#pragma once

#include <vector>

#include "nn/mlp.h"

namespace copac::rl {

using nn::Matrix;
using nn::Vector;

// What a stochastic forward pass leaves for the backward pass.
struct PolicySample {
  Matrix action;    // B x A, tanh(u)
  Vector log_prob;  // B, log density of the action (with the tanh correction)
  Matrix noise;     // B x A, eps ~ N(0, 1), filled by the caller before Sample
  Matrix std;       // B x A
  Matrix in_range;  // B x A, 1 where log_std was not clamped
  nn::MlpWorkspace ws;
  Matrix grad_out;  // B x 2A scratch
};

class SquashedGaussianPolicy {
 public:
  static constexpr float kLogStdMin = -20.0f;
  static constexpr float kLogStdMax = 2.0f;

  SquashedGaussianPolicy(int obs_dim, int act_dim, const std::vector<int>& hidden);

  // Reparameterised sample for obs (B x obs_dim) using sample.noise (B x A).
  void Sample(const Eigen::Ref<const Matrix>& obs, PolicySample& sample) const;
  // tanh(mean): the deterministic action, B x A.
  void Mean(const Eigen::Ref<const Matrix>& obs, nn::MlpWorkspace& ws, Matrix& action) const;
  // Parameter gradients of L given dL/da (B x A) and dL/dlog_prob (B) for the last Sample.
  void Backward(const Eigen::Ref<const Matrix>& grad_action, const Eigen::Ref<const Vector>& grad_log_prob,
                PolicySample& sample);

  nn::Mlp& net() { return net_; }
  const nn::Mlp& net() const { return net_; }
  int obs_dim() const { return net_.input_size(); }
  int act_dim() const { return act_dim_; }

 private:
  nn::Mlp net_;
  int act_dim_;
};

}  // namespace copac::rl
