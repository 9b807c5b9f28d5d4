#include "rl/replay_buffer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace copac::rl {

ReplayBuffer::ReplayBuffer(long capacity, int obs_dim, int act_dim)
    : capacity_(capacity), obs_dim_(obs_dim), act_dim_(act_dim) {
  if (capacity <= 0 || obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("ReplayBuffer needs positive capacity and dimensions, got capacity " +
                                std::to_string(capacity) + ", obs_dim " + std::to_string(obs_dim) + ", act_dim " +
                                std::to_string(act_dim));
  }
  obs_.resize(capacity, obs_dim);
  next_obs_.resize(capacity, obs_dim);
  action_.resize(capacity, act_dim);
  reward_.resize(capacity);
  not_done_.resize(capacity);
}

void ReplayBuffer::Add(const double* obs, const double* action, double reward, const double* next_obs,
                       bool terminated) {
  for (int j = 0; j < obs_dim_; ++j) {
    obs_(next_, j) = static_cast<float>(obs[j]);
    next_obs_(next_, j) = static_cast<float>(next_obs[j]);
  }
  for (int j = 0; j < act_dim_; ++j) action_(next_, j) = static_cast<float>(action[j]);
  reward_[next_] = static_cast<float>(reward);
  not_done_[next_] = terminated ? 0.0f : 1.0f;
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
}

void ReplayBuffer::Sample(int size, Rng& rng, Batch& batch) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::Sample on an empty buffer");
  batch.obs.resize(size, obs_dim_);
  batch.next_obs.resize(size, obs_dim_);
  batch.action.resize(size, act_dim_);
  batch.reward.resize(size);
  batch.not_done.resize(size);
  // rows are contiguous (row-major), so each is one memcpy
  const size_t obs_bytes = sizeof(float) * obs_dim_, act_bytes = sizeof(float) * act_dim_;
  for (int i = 0; i < size; ++i) {
    const long k = static_cast<long>(UniformIndex(rng, static_cast<uint64_t>(size_)));
    std::memcpy(batch.obs.data() + static_cast<long>(i) * obs_dim_, obs_.data() + k * obs_dim_, obs_bytes);
    std::memcpy(batch.next_obs.data() + static_cast<long>(i) * obs_dim_, next_obs_.data() + k * obs_dim_, obs_bytes);
    std::memcpy(batch.action.data() + static_cast<long>(i) * act_dim_, action_.data() + k * act_dim_, act_bytes);
    batch.reward[i] = reward_[k];
    batch.not_done[i] = not_done_[k];
  }
}

void ReplayBuffer::Serialize(nn::BinaryWriter& out) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(act_dim_);
  out.WriteU64(static_cast<uint64_t>(size_));
  out.WriteU64(static_cast<uint64_t>(next_));
  // rows [0, size) hold data whether or not the buffer has wrapped
  out.WriteFloats(obs_.data(), size_ * obs_dim_);
  out.WriteFloats(next_obs_.data(), size_ * obs_dim_);
  out.WriteFloats(action_.data(), size_ * act_dim_);
  out.WriteFloats(reward_.data(), size_);
  out.WriteFloats(not_done_.data(), size_);
}

void ReplayBuffer::Deserialize(nn::BinaryReader& in) {
  const int obs_dim = in.ReadI32(), act_dim = in.ReadI32();
  if (obs_dim != obs_dim_ || act_dim != act_dim_) {
    throw std::runtime_error(in.context() + ": replay buffer holds obs_dim " + std::to_string(obs_dim) + ", act_dim " +
                             std::to_string(act_dim) + "; expected " + std::to_string(obs_dim_) + ", " +
                             std::to_string(act_dim_));
  }
  const long size = static_cast<long>(in.ReadU64()), next = static_cast<long>(in.ReadU64());
  // next == size unless the saved buffer was full, when next is its oldest row
  if (size < 0 || next < 0 || next > size || size > capacity_) {
    throw std::runtime_error(in.context() + ": replay buffer of " + std::to_string(size) + " transitions (next slot " +
                             std::to_string(next) + ") does not fit capacity " + std::to_string(capacity_));
  }
  in.ReadFloats(obs_.data(), size * obs_dim_);
  in.ReadFloats(next_obs_.data(), size * obs_dim_);
  in.ReadFloats(action_.data(), size * act_dim_);
  in.ReadFloats(reward_.data(), size);
  in.ReadFloats(not_done_.data(), size);
  // a NaN or inf in a stored transition would reach the first update's loss
  auto finite = [size](const auto& m) { return m.topRows(size).allFinite(); };
  if (!finite(obs_) || !finite(next_obs_) || !finite(action_) || !reward_.head(size).allFinite() ||
      !not_done_.head(size).allFinite()) {
    size_ = next_ = 0;  // what was read is not kept
    throw std::runtime_error(in.context() + ": replay buffer holds a non-finite transition");
  }
  size_ = size;
  next_ = next % capacity_;
  if (size < capacity_ && next != size) {
    // a full buffer grown on resume: its oldest row, at `next`, moves to row 0, so that writing
    // continues after the newest row and overwrites the oldest first once full again
    auto rotate = [&](float* data, int width) { std::rotate(data, data + next * width, data + size * width); };
    rotate(obs_.data(), obs_dim_);
    rotate(next_obs_.data(), obs_dim_);
    rotate(action_.data(), act_dim_);
    rotate(reward_.data(), 1);
    rotate(not_done_.data(), 1);
    next_ = size;
  }
}

}  // namespace copac::rl
