#include "controller/fixed_objective.h"

#include <algorithm>
#include <cmath>

namespace copac::controller {

void FixedObjective::Resize(const FixedMlp* f_hat, const FixedMlp* q1, const FixedMlp* q2, int obs_dim, int stim_dim,
                            int rows, bool gradient) {
  f_hat_ = f_hat;
  q_[0] = q1;
  q_[1] = q2;
  obs_dim_ = obs_dim;
  stim_dim_ = stim_dim;
  act_dim_ = f_hat->output_size();
  rows_ = rows;
  tile_ = gradient ? rows : std::min(rows, kTileRows);
  model_pass_.Resize(*f_hat, tile_, obs_dim, gradient);
  for (int j = 0; j < 2; ++j) {
    critic_pass_[j].Resize(*q_[j], tile_, obs_dim, gradient);
    grad_q_[j] = nn::Matrix::Zero(rows, 1);
  }
  obs_ = nn::Vector::Zero(obs_dim);
  grad_a_ = nn::Matrix::Zero(rows, act_dim_);
  grad_c_ = nn::Matrix::Zero(rows, stim_dim);
  value_ = nn::Vector::Zero(rows);
}

void FixedObjective::SetState(const double* obs) noexcept {
  for (int k = 0; k < obs_dim_; ++k) obs_[k] = static_cast<float>(obs[k]);
  model_pass_.SetFixedInputs(*f_hat_, obs_.data());
  critic_pass_[0].SetFixedInputs(*q_[0], obs_.data());
  critic_pass_[1].SetFixedInputs(*q_[1], obs_.data());
}

void FixedObjective::Evaluate(const nn::Matrix& c, bool gradient) noexcept {
  for (int first = 0; first < rows_; first += tile_) {
    const int n = std::min(tile_, rows_ - first);
    const nn::Matrix& actions = model_pass_.Forward(*f_hat_, c.data() + first * c.cols(), c.cols(), n);
    const nn::Matrix& v1 = critic_pass_[0].Forward(*q_[0], actions.data(), actions.cols(), n);
    const nn::Matrix& v2 = critic_pass_[1].Forward(*q_[1], actions.data(), actions.cols(), n);
    for (int i = 0; i < n; ++i) value_[first + i] = std::fmin(v1(i, 0), v2(i, 0));
  }
  if (!gradient) return;
  // with a gradient the tile is the whole batch: the critics' outputs are all rows'
  const nn::Matrix& v1 = critic_pass_[0].output();
  const nn::Matrix& v2 = critic_pass_[1].output();
  // d min(Q1, Q2) / d a goes through the smaller critic, then through f_hat to c
  bool used[2] = {false, false};
  for (int i = 0; i < rows_; ++i) {
    const bool first = v1(i, 0) <= v2(i, 0);
    grad_q_[0](i, 0) = first ? 1.0f : 0.0f;
    grad_q_[1](i, 0) = first ? 0.0f : 1.0f;
    used[0] |= first;
    used[1] |= !first;
  }
  // a critic no row takes the minimum from contributes exactly zero: skip its backward pass
  if (used[0])
    grad_a_ = critic_pass_[0].InputGradient(*q_[0], grad_q_[0]);
  else
    grad_a_.setZero();
  if (used[1]) grad_a_ += critic_pass_[1].InputGradient(*q_[1], grad_q_[1]);
  grad_c_ = model_pass_.InputGradient(*f_hat_, grad_a_);
}

size_t FixedObjective::bytes() const {
  return model_pass_.bytes() + critic_pass_[0].bytes() + critic_pass_[1].bytes() +
         sizeof(float) *
             (obs_.size() + grad_q_[0].size() + grad_q_[1].size() + grad_a_.size() + grad_c_.size() + value_.size());
}

}  // namespace copac::controller
