#include "copac/gradient_search.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rl/random.h"

namespace copac {

void GradientSearchSettings::Validate() const {
  if (starts < 1) throw std::invalid_argument("GradientSearchSettings.starts should be >= 1");
  if (iterations < 0) throw std::invalid_argument("GradientSearchSettings.iterations should be >= 0");
  if (!(step > 0)) throw std::invalid_argument("GradientSearchSettings.step should be positive");
}

GradientSearch::GradientSearch(int obs_dim, int stim_dim, double amplitude, GradientSearchSettings settings)
    : obs_dim_(obs_dim), stim_dim_(stim_dim), amplitude_(amplitude), settings_(settings) {
  settings_.Validate();
  if (obs_dim < 1 || stim_dim < 1 || !(amplitude > 0)) {
    throw std::invalid_argument("GradientSearch needs obs_dim, stim_dim >= 1 and amplitude > 0");
  }
  // start 0 is no stimulation; the others are fixed uniform points, the same for every decision
  starts_ = nn::Matrix::Zero(settings_.starts, stim_dim);
  rl::Rng rng(settings_.seed);
  for (int i = 1; i < settings_.starts; ++i) {
    for (int k = 0; k < stim_dim; ++k) starts_(i, k) = static_cast<float>(amplitude * (2.0 * rl::UniformFloat(rng) - 1.0));
  }
  model_in_.resize(settings_.starts, obs_dim + stim_dim);
  value_.resize(settings_.starts);
}

void GradientSearch::Evaluate(const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, bool gradient) {
  const int n = settings_.starts, act_dim = f_hat.output_size();
  model_in_.rightCols(stim_dim_) = c_;
  const nn::Matrix& actions = f_hat.Forward(model_in_, model_ws_);
  critic_in_.rightCols(act_dim) = actions;
  const nn::Matrix& v1 = q1.Forward(critic_in_, critic_ws_[0]);
  const nn::Matrix& v2 = q2.Forward(critic_in_, critic_ws_[1]);
  for (int i = 0; i < n; ++i) value_[i] = std::fmin(v1(i, 0), v2(i, 0));
  if (!gradient) return;
  // d min(Q1, Q2) / d a goes through the smaller critic, then through f_hat to c
  for (int i = 0; i < n; ++i) {
    const bool first = v1(i, 0) <= v2(i, 0);
    grad_q_[0](i, 0) = first ? 1.0f : 0.0f;
    grad_q_[1](i, 0) = first ? 0.0f : 1.0f;
  }
  grad_a_ = q1.InputGradient(grad_q_[0], critic_ws_[0]).rightCols(act_dim);
  grad_a_ += q2.InputGradient(grad_q_[1], critic_ws_[1]).rightCols(act_dim);
  grad_c_ = f_hat.InputGradient(grad_a_, model_ws_).rightCols(stim_dim_);
}

double GradientSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                              double* stim) {
  const int n = settings_.starts, act_dim = f_hat.output_size();
  if (f_hat.input_size() != obs_dim_ + stim_dim_ || q1.input_size() != obs_dim_ + act_dim ||
      q2.input_size() != obs_dim_ + act_dim || q1.output_size() != 1 || q2.output_size() != 1) {
    throw std::invalid_argument("GradientSearch: f_hat, Q1 and Q2 do not fit obs_dim " + std::to_string(obs_dim_) +
                                " and stim_dim " + std::to_string(stim_dim_));
  }
  for (int i = 0; i < obs_dim_; ++i) model_in_.col(i).setConstant(static_cast<float>(obs[i]));
  critic_in_.resize(n, obs_dim_ + act_dim);
  critic_in_.leftCols(obs_dim_) = model_in_.leftCols(obs_dim_);
  grad_q_[0].resize(n, 1);
  grad_q_[1].resize(n, 1);
  c_ = starts_;
  float best = -INFINITY;
  const float amp = static_cast<float>(amplitude_);
  for (int it = 0; it <= settings_.iterations; ++it) {
    const bool last = it == settings_.iterations;
    Evaluate(f_hat, q1, q2, !last);
    for (int i = 0; i < n; ++i) {
      if (value_[i] > best) {
        best = value_[i];
        for (int k = 0; k < stim_dim_; ++k) stim[k] = c_(i, k);
      }
    }
    if (last) break;
    // a normalised step that shrinks linearly, then back into the box
    const float length = static_cast<float>(settings_.step * amplitude_ * (1.0 - double(it) / settings_.iterations));
    for (int i = 0; i < n; ++i) {
      const float norm = grad_c_.row(i).norm();
      if (norm > 0) c_.row(i) += (length / norm) * grad_c_.row(i);
    }
    c_ = c_.cwiseMax(-amp).cwiseMin(amp);
  }
  return best;
}

}  // namespace copac
