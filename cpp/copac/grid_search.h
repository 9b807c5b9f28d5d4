// The reference's stimulation argmax (SPEC 6): every point of a regular grid over
// [-amplitude, amplitude]^d evaluated as one batch, c* = argmax min(Q1, Q2)(s, f_hat(s, c)).
#pragma once

#include <array>

#include "nn/mlp.h"

namespace copac {

class GridSearch {
 public:
  // points_per_dim^stim_dim candidates (100 per dimension for acting, 50 for Q targets).
  GridSearch(int obs_dim, int stim_dim, int points_per_dim, double amplitude);

  // Writes c* (stim_dim) for observation `obs` and returns its objective. f_hat maps
  // (obs, stim) to [-1, 1] actions; q1, q2 map (obs, action) to values. Allocation-free after
  // the first call.
  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim);

  const nn::Matrix& candidates() const { return grid_; }  // N x stim_dim
  int obs_dim() const { return obs_dim_; }
  int stim_dim() const { return stim_dim_; }

 private:
  int obs_dim_, stim_dim_;
  nn::Matrix grid_;
  nn::Matrix model_in_, critic_in_;
  nn::MlpWorkspace model_ws_;
  std::array<nn::MlpWorkspace, 2> critic_ws_;
};

}  // namespace copac
