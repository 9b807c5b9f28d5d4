// The coprocessor MDPs of docs/spec.md §1: M-bar, the world driven through an (injured) brain by
// stimulation, and M-hat, the world driven through a brain model f-hat. Both take a
// stimulation c in the envelope's box as their action and report the world action used.
#pragma once

#include <memory>
#include <optional>

#include "copac/stimulated_brain.h"
#include "nn/mlp.h"
#include "sim/task.h"

namespace copac {

struct CoprocessorStep {
  sim::StepResult result;
  safety::EnvelopeReport envelope;
  // M-hat only: f-hat's world action was not finite (its float arithmetic overflowed), so the
  // task was not stepped; the observation is unchanged and the episode is over (truncated).
  bool model_nonfinite = false;
};

// M-bar = task + brain: a = f(s, envelope(c)), s' ~ P(s, a).
class CoprocessorMdp {
 public:
  CoprocessorMdp(std::unique_ptr<sim::Task> task, std::unique_ptr<brain::Brain> brain,
                 safety::EnvelopeSettings envelope);

  // Resets the task (from `seed`) and the brain and envelope; writes the first observation.
  void Reset(uint64_t seed, Eigen::Ref<sim::Vec> obs);
  // One step with stimulation `stim` (stim_dim); writes the next observation, the world action
  // the brain produced (act_dim, task units) and the stimulation the brain received.
  CoprocessorStep Step(const Eigen::Ref<const sim::Vec>& stim, Eigen::Ref<sim::Vec> obs,
                       Eigen::Ref<sim::Vec> world_action, Eigen::Ref<sim::Vec> applied_stim);

  sim::Task& task() { return *task_; }
  StimulatedBrain& brain() { return brain_; }
  int stim_dim() const { return brain_.stim_dim(); }
  // Stimulations the envelope changed in the current episode.
  long envelope_events() const { return episode_events_; }
  // The observation the next Step starts from (the brain reads it).
  const sim::Vec& observation() const { return obs_; }

  // Everything that changes while the M-bar runs (the task's SaveState, the last observation, the
  // brain's state, the envelope's state and the episode's envelope events), so that an M-bar built
  // the same way (same task, brain and envelope) continues bit for bit, e.g. a copied Gymnasium
  // env. LoadState checks sizes and values (the observation finite in float, the brain's and the
  // envelope's states by their own checks) and throws std::runtime_error / std::invalid_argument.
  void SaveState(nn::BinaryWriter& out) const;
  void LoadState(nn::BinaryReader& in);

 private:
  std::unique_ptr<sim::Task> task_;
  StimulatedBrain brain_;
  sim::Vec obs_;
  long episode_events_ = 0;
};

// M-hat = task + brain model: a = rescale(f_hat([s, envelope(c)])), f_hat's tanh output in
// [-1, 1] mapped to the task's action box (the reference forgot this for Pendulum). With
// `previous_action` f-hat reads [s, a_prev, envelope(c)], a_prev its own last output in [-1, 1]
// units (zero after a reset), as BrainModelSettings.previous_action fits it. With a
// `recording_model` (BrainModelSettings.recorded) f-hat also reads a recording r_prev after
// a_prev: the recording model's prediction from the same input at the step before, and at a reset
// the recording set by set_reset_recording (zero until then).
class ModelMdp {
 public:
  ModelMdp(std::unique_ptr<sim::Task> task, nn::Mlp brain_model, safety::EnvelopeSettings envelope,
           bool previous_action = false, std::optional<nn::Mlp> recording_model = std::nullopt);

  void Reset(uint64_t seed, Eigen::Ref<sim::Vec> obs);
  CoprocessorStep Step(const Eigen::Ref<const sim::Vec>& stim, Eigen::Ref<sim::Vec> obs,
                       Eigen::Ref<sim::Vec> world_action, Eigen::Ref<sim::Vec> applied_stim);

  sim::Task& task() { return *task_; }
  nn::Mlp& brain_model() { return model_; }
  // Throws std::logic_error without one.
  nn::Mlp& recording_model();
  // What a real brain's electrodes record after a reset (stim_dim, finite), the r_prev of every
  // M-hat episode's first step. Throws std::invalid_argument otherwise or without a recording model.
  void set_reset_recording(const Eigen::Ref<const sim::Vec>& recorded);
  int stim_dim() const { return envelope_.dim(); }
  // f-hat's state input the next Step reads: the last observation, then a_prev and r_prev if it
  // reads them.
  const sim::Vec& model_state() const { return state_; }

  // The task's SaveState, the last observation, the envelope's state, a_prev and r_prev if f-hat
  // reads them, and the reset recording (f-hat and the recording model are fixed).
  void SaveState(nn::BinaryWriter& out) const;
  void LoadState(nn::BinaryReader& in);

 private:
  std::unique_ptr<sim::Task> task_;
  nn::Mlp model_;
  std::optional<nn::Mlp> recording_;
  int obs_dim_, action_dim_, recording_dim_;  // a_prev's entries in the state (act_dim or 0), r_prev's
  safety::StimEnvelope envelope_;
  sim::Vec state_;            // [obs, a_prev, r_prev]
  sim::Vec reset_recording_;  // recording_dim_
  nn::Matrix input_;
  nn::MlpWorkspace ws_, recording_ws_;
};

}  // namespace copac
