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

}  // namespace copac::rl
