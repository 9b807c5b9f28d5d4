// CopAC's objective for a batch of candidate stimulations at one state (docs/spec.md §6):
// J(c) = min(Q1, Q2)(s, f_hat(s, c)), and optionally dJ/dc through the smaller critic and f_hat.
// Every stimulation search is built on it.
#pragma once

#include <array>

#include "nn/mlp.h"

namespace copac {

class StimObjective {
 public:
  // Evaluates exactly `rows` candidates per call (a fixed batch keeps the workspaces allocation-free).
  StimObjective(int obs_dim, int stim_dim, int rows);

  // Throws std::invalid_argument unless f_hat maps (obs[, context], stim) to act_dim actions and
  // the critics map (obs, act) to one value. The context is what f_hat reads besides the critics'
  // observation (the previous world action with BrainModelSettings.previous_action, else nothing).
  void CheckNetworks(const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2) const;
  // The state the following evaluations are at: `state` holds f_hat.input_size() - stim_dim
  // entries, the observation the critics read, then f_hat's context.
  void SetState(const double* state, const nn::Mlp& f_hat);
  // value()(i) = J(c.row(i)); with `gradient`, gradient().row(i) = dJ/dc there. Networks must
  // have passed CheckNetworks.
  void Evaluate(const Eigen::Ref<const nn::Matrix>& c, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                bool gradient);

  const nn::Vector& value() const { return value_; }
  const nn::Matrix& gradient() const { return grad_c_; }
  int rows() const { return rows_; }
  int obs_dim() const { return obs_dim_; }
  int stim_dim() const { return stim_dim_; }

 private:
  int obs_dim_, stim_dim_, rows_;
  nn::RowVector obs_;
  nn::Matrix model_in_, critic_in_, grad_q_[2], grad_a_, grad_c_;
  nn::Vector value_;
  nn::MlpWorkspace model_ws_;
  std::array<nn::MlpWorkspace, 2> critic_ws_;
};

}  // namespace copac
