// A soft Q critic as SAC and CQL build it: (obs, action) -> value, ReLU hidden layers.
#pragma once

#include <vector>

#include "nn/mlp.h"
#include "base/random.h"

namespace copac::rl {

// PyTorch-style initialisation from one draw of `rng`, so twin critics built in turn differ.
nn::Mlp NewCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, Rng& rng);

// The actor's loss mean(alpha log pi(a|s) - min(Q1, Q2)(s, a)) over a batch (q1, q2: B x 1 outputs
// of the twin critics at the actor's actions), and its gradient with respect to each critic's
// output, -1/B where that critic is the smaller and 0 elsewhere, written to grad1 and grad2
// (resized to B x 1; no allocation when they already are).
double TwinMinActorLoss(const nn::Matrix& q1, const nn::Matrix& q2, const nn::Vector& log_prob, float alpha,
                        nn::Matrix& grad1, nn::Matrix& grad2);

// The soft Bellman target of the twin critics for a batch: y = r + gamma * not_done *
// (min(Q1', Q2')(s', a') - alpha log pi(a'|s')), from the target critics' B x 1 outputs at the
// sampled next actions; y is resized to B (no allocation when it already is).
void SoftTdTarget(const nn::Matrix& q1_next, const nn::Matrix& q2_next, const nn::Vector& next_log_prob,
                  const nn::Vector& reward, const nn::Vector& not_done, float alpha, float gamma, nn::Vector& y);

}  // namespace copac::rl
