// The brain interface: f(s, c), a (possibly injured) brain that turns an observation and a
// stimulation into a world action in the task's units. Stimulation reaching Act has already
// passed the safety envelope (the coprocessor MDP guarantees it); Act trusts it.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "nn/mlp.h"

namespace copac::brain {

class Brain {
 public:
  virtual ~Brain() = default;

  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
  virtual int stim_dim() const = 0;

  // Starts an episode: recurrent state and stimulation kernels back to their initial values.
  virtual void Reset(uint64_t seed) = 0;
  // action (act_dim) in [act_low, act_high] from obs (obs_dim) and stim (stim_dim). No allocation.
  virtual void Act(const double* obs, const double* stim, double* action) = 0;

  // f(s, c) as one network on [obs, stim] with the world action in [-1, 1] units as output
  // (tanh output, like the brain model f-hat), exact up to float rounding, for a memoryless
  // brain whose response is feed-forward; nullptr for a brain with internal state. The oracle
  // bound searches it with the same searches CopAC runs on f-hat.
  virtual std::unique_ptr<nn::Mlp> ResponseNetwork() const { return nullptr; }

  const std::vector<double>& act_low() const { return act_low_; }
  const std::vector<double>& act_high() const { return act_high_; }

 protected:
  Brain(std::vector<double> act_low, std::vector<double> act_high)
      : act_low_(std::move(act_low)), act_high_(std::move(act_high)) {}
  // tanh output in [-1, 1] -> the task's box
  double Rescale(int j, double unit) const {
    return act_low_[j] + 0.5 * (unit + 1.0) * (act_high_[j] - act_low_[j]);
  }

 private:
  std::vector<double> act_low_, act_high_;
};

}  // namespace copac::brain
