// What rl::Sac (online) and rl::Cql (offline) share: the squashed Gaussian actor, the twin critics
// with their Polyak-averaged targets, the Adam optimisers, the entropy temperature and the RNG that
// initialises and samples them, and the steps of an update that do not depend on where the
// minibatch came from or on how the critics' loss was formed. The two learners construct it in
// the same order and call its steps in the same order, so that one code path serves both.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "base/field_check.h"
#include "base/random.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "rl/gaussian_policy.h"
#include "rl/replay_buffer.h"
#include "rl/twin_worker.h"

namespace copac::rl {

// Scales g so that its norm is at most max_norm (g * max_norm / (|g| + 1e-6) when |g| exceeds it,
// as torch.nn.utils.clip_grad_norm_); returns the norm before clipping.
double ClipGradientNorm(Eigen::Ref<Vector> g, float max_norm);

// The checks of the settings fields SacSettings and CqlSettings share, the ones ActorCritic and
// the update read: hidden, lr, batch_size, tau, gamma, init_alpha.
template <class Settings>
void RequireActorCriticFields(const FieldCheck& check, const Settings& s) {
  check.RequireWidths("hidden", s.hidden);
  check.Require(std::isfinite(s.lr) && s.lr > 0, "lr", "positive and finite", s.lr);
  check.Require(s.batch_size >= 1, "batch_size", ">= 1", s.batch_size);
  check.Require(s.tau > 0 && s.tau <= 1, "tau", "in (0, 1]", s.tau);
  check.Require(s.gamma >= 0 && s.gamma <= 1, "gamma", "in [0, 1]", s.gamma);
  check.Require(std::isfinite(s.init_alpha) && s.init_alpha > 0, "init_alpha", "positive and finite", s.init_alpha);
}

class ActorCritic {
 public:
  // The RNG is seeded with `seed`; the critics are drawn from it in turn, then the actor.
  // threads = 2 runs the twin critics (and TwinWorker::Run's two indices) on two cores.
  ActorCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, float lr, float init_alpha, uint64_t seed,
              int threads);

  double alpha() const;
  // min(Q1, Q2)(obs, action) for a batch (B x obs_dim, B x act_dim in [-1, 1]).
  Vector QValue(const Eigen::Ref<const Matrix>& obs, const Eigen::Ref<const Matrix>& action);
  // tanh(mean) for one observation; no heap allocation after the first call.
  void ActMean(const double* obs, double* action);
  // out = [obs, action], the critics' input.
  void FillCriticInput(const Matrix& obs, const Matrix& action, Matrix& out) const;

  // The soft TD target y = r + gamma * not_done * (min Q'(s', a') - alpha log pi(a'|s')) of the
  // minibatch, a' ~ pi(s') from next_sample, and each critic's output at sa (q[c], the forward
  // pass kept in ws[c] for StepCritics).
  void EvaluateCritics(const Batch& batch, const PolicySample& next_sample, const Matrix& sa, float alpha, float gamma,
                       Vector& target_y, const Matrix* q[2]);
  // Temperature step on the loss -log_alpha * mean(log_prob + target_entropy).
  void StepTemperature(const Vector& log_prob, float target_entropy);
  // Each critic c: backward of grad_q[c] through its forward pass kept in ws[c], its Adam step
  // (the gradient clipped to grad_clip first when grad_clip > 0), then its output at sa_pi (the
  // states with the actor's actions) into q_pi[c], with the forward pass kept in pi_ws[c].
  void StepCritics(const std::array<Matrix, 2>& grad_q, float grad_clip, const Matrix& sa_pi, const Matrix* q_pi[2]);
  // The actor's step on mean(alpha log pi(a_pi|s) - min(Q1, Q2)(s, a_pi)), q_pi from StepCritics
  // and pi_sample the actor's sample that made a_pi; the gradient is clipped as in StepCritics.
  // Returns the loss.
  double StepActor(const Matrix* const q_pi[2], PolicySample& pi_sample, float alpha, float grad_clip);
  // target <- (1 - tau) target + tau critic, for both critics.
  void UpdateTargets(float tau);

  int obs_dim, act_dim;
  Rng rng;
  SquashedGaussianPolicy actor;
  std::array<nn::Mlp, 2> critic;
  std::array<nn::Mlp, 2> target;
  nn::Adam actor_adam;
  std::array<nn::Adam, 2> critic_adam;
  Vector log_alpha;  // one entry, so that Adam applies to it unchanged
  nn::Adam alpha_adam;
  std::unique_ptr<TwinWorker> twin;  // behind a pointer so that the learners stay movable
  // forward passes kept for the backward ones: the critics at the minibatch, the target critics
  // at the next states, the critics at the actor's actions
  std::array<nn::MlpWorkspace, 2> ws, target_ws, pi_ws;

 private:
  // scratch, sized on first use
  nn::MlpWorkspace act_ws_;
  Matrix obs_row_, act_row_, sa_next_, grad_pi_[2], grad_action_;
  Vector alpha_grad_, grad_log_prob_, clipped_[2], actor_clipped_;
};

}  // namespace copac::rl
