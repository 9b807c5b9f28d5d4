#include "copac/grid_search.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac {

GridSearch::GridSearch(int obs_dim, int stim_dim, int points_per_dim, double amplitude)
    : obs_dim_(obs_dim), stim_dim_(stim_dim) {
  if (obs_dim < 1 || stim_dim < 1 || points_per_dim < 2 || !(amplitude > 0)) {
    throw std::invalid_argument("GridSearch needs obs_dim, stim_dim >= 1, points_per_dim >= 2, amplitude > 0");
  }
  const double count = std::pow(static_cast<double>(points_per_dim), stim_dim);
  if (count > 4e6) {
    throw std::invalid_argument("a grid of " + std::to_string(points_per_dim) + "^" + std::to_string(stim_dim) +
                                " candidates is too large; use a gradient or sampling search for this stim_dim");
  }
  const long n = static_cast<long>(count);
  grid_.resize(n, stim_dim);
  // candidate i enumerates the grid like nested loops, last dimension fastest
  for (long i = 0; i < n; ++i) {
    long rest = i;
    for (int k = stim_dim - 1; k >= 0; --k) {
      const long index = rest % points_per_dim;
      rest /= points_per_dim;
      grid_(i, k) = static_cast<float>(-amplitude + 2.0 * amplitude * index / (points_per_dim - 1));
    }
  }
  model_in_.resize(n, obs_dim + stim_dim);
  model_in_.rightCols(stim_dim) = grid_;
}

double GridSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                          double* stim) {
  const long n = grid_.rows();
  const int act_dim = f_hat.output_size();
  if (f_hat.input_size() != obs_dim_ + stim_dim_ || q1.input_size() != obs_dim_ + act_dim ||
      q2.input_size() != obs_dim_ + act_dim) {
    throw std::invalid_argument("GridSearch: f_hat, Q1 and Q2 do not fit obs_dim " + std::to_string(obs_dim_) +
                                " and stim_dim " + std::to_string(stim_dim_));
  }
  for (int i = 0; i < obs_dim_; ++i) model_in_.col(i).setConstant(static_cast<float>(obs[i]));
  const nn::Matrix& actions = f_hat.Forward(model_in_, model_ws_);
  critic_in_.resize(n, obs_dim_ + act_dim);
  critic_in_.leftCols(obs_dim_) = model_in_.leftCols(obs_dim_);
  critic_in_.rightCols(act_dim) = actions;
  const nn::Matrix& v1 = q1.Forward(critic_in_, critic_ws_[0]);
  const nn::Matrix& v2 = q2.Forward(critic_in_, critic_ws_[1]);
  long best = 0;
  float best_value = -INFINITY;
  for (long i = 0; i < n; ++i) {
    const float v = std::fmin(v1(i, 0), v2(i, 0));
    if (v > best_value) {
      best_value = v;
      best = i;
    }
  }
  for (int k = 0; k < stim_dim_; ++k) stim[k] = grid_(best, k);
  return best_value;
}

}  // namespace copac
