// What the online protocol (docs/spec.md §10) drives: a coprocessor that chooses stimulation from the
// world state and learns from the real episodes it takes part in.
#pragma once

#include <stdexcept>
#include <string>

#include "nn/binary_io.h"

namespace copac {

// One real step of an online episode, as a learner sees it. The pointers are valid only during
// the Observe call that receives them.
struct Transition {
  const double* obs = nullptr;           // obs_dim: the observation the step started from
  const double* applied_stim = nullptr;  // stim_dim: what the brain received (after the envelope)
  const double* world_action = nullptr;  // act_dim, task units: what the brain produced
  double reward = 0.0;
  const double* next_obs = nullptr;  // obs_dim: the observation the step led to
  // A true end of the MDP: no value is bootstrapped past it. A time limit is `truncated`.
  bool terminated = false;
  bool truncated = false;
};

// What a coprocessor senses at a decision besides the observation. The pointers are valid only
// during the Perceive call that receives them.
struct Percept {
  const double* world_action = nullptr;  // act_dim, task units: the last step's; nullptr after a reset
  const double* recorded = nullptr;      // recorded_size: the electrodes' recording of M1 now; nullptr if none
  int recorded_size = 0;
  bool episode_over = false;  // the step ended the episode (an unstable MuJoCo step too)
};

class StimulationPolicy {
 public:
  virtual ~StimulationPolicy() = default;
  // Writes the stimulation for observation `obs`. `training`: a real online episode (a
  // collection policy may explore); otherwise an evaluation episode (deterministic).
  virtual void Act(const double* obs, bool training, double* stim) = 0;
  // After each real step of an online episode (an unstable MuJoCo step is not one).
  virtual void Observe(const Transition& step) = 0;
  // After every reset and every step of every episode, training or evaluation (after Observe, if
  // any): what the coprocessor senses besides the observation. A policy that decides from it (CopAC
  // whose f-hat reads the previous world action or the recording, BrainModelSettings) needs it;
  // the others ignore it.
  virtual void Perceive(const Percept& percept) { (void)percept; }
  // After each online episode.
  virtual void EndEpisode() = 0;
  virtual int obs_dim() const = 0;
  virtual int stim_dim() const = 0;

  // Checkpoints between online episodes (copac/policy_checkpoint.h writes them to files): the
  // state every later episode depends on (networks, optimiser moments, buffers, RNG engines,
  // counters), after EndEpisode. A policy that cannot be checkpointed throws std::logic_error.
  virtual void SaveState(nn::BinaryWriter& out) const {
    (void)out;
    throw std::logic_error("this stimulation policy cannot be checkpointed");
  }
  // Restores SaveState's output into a policy constructed with the same arguments. The data is
  // untrusted: every size is checked before anything is allocated, and a mismatch (another
  // policy kind, other network sizes or settings) throws std::runtime_error naming it. After a
  // throw the policy may be partly overwritten: discard it.
  virtual void LoadState(nn::BinaryReader& in) {
    (void)in;
    throw std::logic_error("this stimulation policy cannot be checkpointed");
  }
};

// The head of a policy state (SaveState): the policy kind's tag, then the stimulation amplitude,
// which every policy's state depends on. ReadStateHead throws std::runtime_error naming the
// kind or the amplitude the file holds when they are not `tag` (described as `kind`) and `amplitude`.
inline void WriteStateHead(nn::BinaryWriter& out, const char* tag, double amplitude) {
  out.WriteString(tag);
  out.WriteF64(amplitude);
}
inline void ReadStateHead(nn::BinaryReader& in, const char* tag, const char* kind, double amplitude) {
  const std::string saved_tag = in.ReadString();
  if (saved_tag != tag) {
    throw std::runtime_error(in.context() + ": holds the state of '" + saved_tag + "', not of " + kind + " ('" + tag +
                             "')");
  }
  const double saved = in.ReadF64();
  if (saved != amplitude) {
    throw std::runtime_error(in.context() + ": the checkpoint's policy has amplitude " + std::to_string(saved) +
                             ", this one " + std::to_string(amplitude));
  }
}

// No stimulation: the healthy and injured reference lines.
class ZeroStimulation : public StimulationPolicy {
 public:
  ZeroStimulation(int obs_dim, int stim_dim) : obs_dim_(obs_dim), stim_dim_(stim_dim) {}
  void Act(const double*, bool, double* stim) override {
    for (int k = 0; k < stim_dim_; ++k) stim[k] = 0.0;
  }
  void Observe(const Transition&) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return obs_dim_; }
  int stim_dim() const override { return stim_dim_; }
  void SaveState(nn::BinaryWriter&) const override {}  // nothing to keep
  void LoadState(nn::BinaryReader&) override {}

 private:
  int obs_dim_, stim_dim_;
};

}  // namespace copac
