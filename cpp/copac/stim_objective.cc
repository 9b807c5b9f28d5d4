#include "copac/stim_objective.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac {

StimObjective::StimObjective(int obs_dim, int stim_dim, int rows)
    : obs_dim_(obs_dim), stim_dim_(stim_dim), rows_(rows) {
  if (obs_dim < 1 || stim_dim < 1 || rows < 1) {
    throw std::invalid_argument("StimObjective needs obs_dim, stim_dim and rows >= 1");
  }
  obs_ = nn::RowVector::Zero(obs_dim);
  model_in_ = nn::Matrix::Zero(rows, obs_dim + stim_dim);
  value_.resize(rows);
  for (auto& g : grad_q_) g.resize(rows, 1);
}

void StimObjective::CheckNetworks(const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2) const {
  const int act_dim = f_hat.output_size();
  if (f_hat.input_size() < obs_dim_ + stim_dim_ || q1.input_size() != obs_dim_ + act_dim ||
      q2.input_size() != obs_dim_ + act_dim || q1.output_size() != 1 || q2.output_size() != 1) {
    throw std::invalid_argument("stimulation search: f_hat (" + std::to_string(f_hat.input_size()) + " -> " +
                                std::to_string(act_dim) + "), Q1 (" + std::to_string(q1.input_size()) + " -> " +
                                std::to_string(q1.output_size()) + ") and Q2 do not fit obs_dim " +
                                std::to_string(obs_dim_) + " and stim_dim " + std::to_string(stim_dim_));
  }
}

void StimObjective::SetState(const double* state, const nn::Mlp& f_hat) {
  // the width changes only when f_hat's does (once per agent): a one-time allocation
  if (model_in_.cols() != f_hat.input_size()) model_in_ = nn::Matrix::Zero(rows_, f_hat.input_size());
  for (int i = 0; i < obs_dim_; ++i) obs_[i] = static_cast<float>(state[i]);
  for (int i = 0; i < f_hat.input_size() - stim_dim_; ++i) model_in_.col(i).setConstant(static_cast<float>(state[i]));
}

void StimObjective::Evaluate(const Eigen::Ref<const nn::Matrix>& c, const nn::Mlp& f_hat, const nn::Mlp& q1,
                             const nn::Mlp& q2, bool gradient) {
  const int act_dim = f_hat.output_size();
  model_in_.rightCols(stim_dim_) = c;
  const nn::Matrix& actions = f_hat.Forward(model_in_, model_ws_);
  if (critic_in_.cols() != obs_dim_ + act_dim) critic_in_.resize(rows_, obs_dim_ + act_dim);
  critic_in_.leftCols(obs_dim_).rowwise() = obs_;
  critic_in_.rightCols(act_dim) = actions;
  const nn::Matrix& v1 = q1.Forward(critic_in_, critic_ws_[0]);
  const nn::Matrix& v2 = q2.Forward(critic_in_, critic_ws_[1]);
  for (int i = 0; i < rows_; ++i) value_[i] = std::fmin(v1(i, 0), v2(i, 0));
  if (!gradient) return;
  // d min(Q1, Q2) / d a goes through the smaller critic, then through f_hat to c
  for (int i = 0; i < rows_; ++i) {
    const bool first = v1(i, 0) <= v2(i, 0);
    grad_q_[0](i, 0) = first ? 1.0f : 0.0f;
    grad_q_[1](i, 0) = first ? 0.0f : 1.0f;
  }
  grad_a_ = q1.InputGradient(grad_q_[0], critic_ws_[0]).rightCols(act_dim);
  grad_a_ += q2.InputGradient(grad_q_[1], critic_ws_[1]).rightCols(act_dim);
  grad_c_ = f_hat.InputGradient(grad_a_, model_ws_).rightCols(stim_dim_);
}

}  // namespace copac
