// The offline dataset of healthy-brain interactions (docs/spec.md §8, offline Q): episodes of a task driven
// by its healthy SAC actor, recorded as transitions in [-1, 1] action units.
#pragma once

#include <cstdint>
#include <vector>

#include "nn/mlp.h"
#include "nn/types.h"
#include "sim/task.h"

namespace copac::rl {

using nn::Matrix;
using nn::Vector;

struct RolloutDataset {
  Matrix obs;                    // n x obs_dim
  Matrix action;                 // n x act_dim, in [-1, 1] (the actor's tanh output)
  Vector reward;                 // n
  Matrix next_obs;               // n x obs_dim
  std::vector<bool> terminated;  // n: a true MDP end
  std::vector<bool> truncated;   // n: the time limit (the episode's last step otherwise)
  std::vector<double> episode_returns;
  std::vector<long> episode_lengths;  // transitions kept per episode
};

// Runs `episodes` episodes of `task` with the healthy SAC actor (obs -> [mean, log_std], the
// packaged world actor). sample_actions: a = tanh(mean + std * eps) with eps ~ N(0, 1), the actor's
// own stochastic policy, so that the data hold more than one action per state (the healthy brain
// "with its motor noise"); otherwise tanh(mean), the deterministic brain. Episode starts are seeded
// from `seed`. A MuJoCo-unstable step is void: it ends its episode and is not recorded.
RolloutDataset CollectRollouts(sim::Task& task, const nn::Mlp& actor, int episodes, bool sample_actions, uint64_t seed);

}  // namespace copac::rl
