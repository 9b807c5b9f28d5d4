// A uniform replay buffer of transitions (s, a, r, s', terminated), float32, fixed capacity,
// allocated once; the oldest transition is overwritten when full.
#pragma once

#include "nn/binary_io.h"
#include "nn/types.h"
#include "base/random.h"

namespace copac::rl {

using nn::Matrix;
using nn::Vector;

struct Batch {
  Matrix obs;       // B x obs_dim
  Matrix action;    // B x act_dim
  Vector reward;    // B
  Matrix next_obs;  // B x obs_dim
  Vector not_done;  // B: 0 where the transition terminated the MDP, else 1
};

class ReplayBuffer {
 public:
  ReplayBuffer(long capacity, int obs_dim, int act_dim);

  // Stores one transition (pointers to obs_dim / act_dim / obs_dim floats' worth of doubles).
  void Add(const double* obs, const double* action, double reward, const double* next_obs, bool terminated);
  // Fills `batch` (sized on first use) with `size` transitions drawn uniformly with replacement.
  void Sample(int size, Rng& rng, Batch& batch) const;

  long size() const { return size_; }
  long capacity() const { return capacity_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }

  void Serialize(nn::BinaryWriter& out) const;
  // Restores contents saved from a buffer of the same dimensions and at most this capacity. A
  // larger capacity grows the buffer: the saved transitions are kept, oldest first.
  void Deserialize(nn::BinaryReader& in);

 private:
  long capacity_;
  int obs_dim_, act_dim_;
  long size_ = 0;
  long next_ = 0;  // slot of the next write
  Matrix obs_, action_, next_obs_;
  Vector reward_, not_done_;
};

}  // namespace copac::rl
