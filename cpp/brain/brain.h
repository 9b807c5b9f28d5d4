// The brain interface: f(s, c), a (possibly injured) brain that turns an observation and a
// stimulation into a world action in the task's units. Stimulation reaching Act has already
// passed the safety envelope (the coprocessor MDP guarantees it); Act trusts it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "nn/mlp.h"

namespace copac::brain {

// A brain's parts, for inspection (Python's brain_state()) and error messages: its kind, how
// its state vector is laid out, and its masks, weights and activity as named values.
struct BrainDescription {
  using Value = std::variant<nn::Matrix, Eigen::VectorXf, Eigen::VectorXd, std::vector<int>, double>;
  std::string kind;          // "mlp", "mrnn"; empty for a brain that does not describe itself
  std::string state_layout;  // the parts of the state vector, e.g. "x: 300, r: 300, ..."; empty if stateless
  std::vector<std::pair<std::string, Value>> parts;
};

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

  // --- the brain's state, for clones and one-step look-ahead (oracles, tests) ---------------
  // Everything besides obs and stim that the next Act depends on (a recurrent brain's activity,
  // its electrodes' carried-over current), as state_size() doubles; 0 for a stateless brain.
  // The safety envelope's state (slew, charge) is not the brain's: StimEnvelope keeps its own.
  // The defaults are a memoryless brain's: no state, and ActFrom is Act.
  virtual int state_size() const { return 0; }
  // Writes the state to `state` (state_size() doubles). No allocation.
  virtual void SaveState(double*) const {}
  // Makes `state` (from SaveState, or edited) the brain's state. Throws std::invalid_argument,
  // leaving the brain as it was, if an entry is one the brain cannot be in (not finite, activity
  // on a silenced unit). No allocation unless it throws.
  virtual void RestoreState(const double*) {}
  // Throws std::invalid_argument naming the entry if RestoreState would reject `state`.
  virtual void CheckState(const double*) const {}
  // Writes the action Act(obs, stim) would write after RestoreState(state), without changing the
  // brain's state; `state` is not validated (use RestoreState for untrusted input). No allocation.
  virtual void ActFrom(const double*, const double* obs, const double* stim, double* action) { Act(obs, stim, action); }

  // --- inspection -----------------------------------------------------------------------
  virtual BrainDescription Describe() const { return {}; }
  // What the stimulation electrodes record, recorded_size() values (0: the brain has no
  // recording sites). An extension of the paper, which only stimulates. No allocation.
  virtual int recorded_size() const { return 0; }
  virtual void RecordedActivity(double*) const {}

  const std::vector<double>& act_low() const { return act_low_; }
  const std::vector<double>& act_high() const { return act_high_; }

 protected:
  Brain(std::vector<double> act_low, std::vector<double> act_high)
      : act_low_(std::move(act_low)), act_high_(std::move(act_high)) {}
  // tanh output in [-1, 1] -> the task's box
  double Rescale(int j, double unit) const { return act_low_[j] + 0.5 * (unit + 1.0) * (act_high_[j] - act_low_[j]); }

 private:
  std::vector<double> act_low_, act_high_;
};

}  // namespace copac::brain
