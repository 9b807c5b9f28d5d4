// A soft Q critic as SAC and CQL build it: (obs, action) -> value, ReLU hidden layers.
#pragma once

#include <vector>

#include "nn/mlp.h"
#include "base/random.h"

namespace copac::rl {

// PyTorch-style initialisation from one draw of `rng`, so twin critics built in turn differ.
nn::Mlp NewCritic(int obs_dim, int act_dim, const std::vector<int>& hidden, Rng& rng);

}  // namespace copac::rl
