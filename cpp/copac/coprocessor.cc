#include "copac/coprocessor.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace copac {
namespace {

void CheckSize(const Eigen::Ref<const sim::Vec>& v, int size, const char* what) {
  if (v.size() != size) {
    throw std::invalid_argument(std::string(what) + ".size should be " + std::to_string(size) + ", got " +
                                std::to_string(v.size()));
  }
}

}  // namespace

CoprocessorMdp::CoprocessorMdp(std::unique_ptr<sim::Task> task, std::unique_ptr<brain::Brain> brain,
                               safety::EnvelopeSettings envelope)
    : task_(std::move(task)), brain_(std::move(brain), envelope), obs_(sim::Vec::Zero(task_->spec().obs_dim)) {
  const sim::TaskSpec& spec = task_->spec();
  if (brain_.brain().obs_dim() != spec.obs_dim || brain_.brain().act_dim() != spec.act_dim) {
    throw std::invalid_argument("the brain maps " + std::to_string(brain_.brain().obs_dim()) + " observations to " +
                                std::to_string(brain_.brain().act_dim()) + " actions; task " + spec.id + " has " +
                                std::to_string(spec.obs_dim) + " and " + std::to_string(spec.act_dim));
  }
}

void CoprocessorMdp::Reset(uint64_t seed, Eigen::Ref<sim::Vec> obs) {
  task_->Reset(seed, obs);
  brain_.Reset(seed);
  obs_ = obs;
  episode_events_ = 0;
}

CoprocessorStep CoprocessorMdp::Step(const Eigen::Ref<const sim::Vec>& stim, Eigen::Ref<sim::Vec> obs,
                                     Eigen::Ref<sim::Vec> world_action, Eigen::Ref<sim::Vec> applied_stim) {
  // stimulation may be anything, NaN included: the envelope handles it, sizes must fit
  CheckSize(stim, stim_dim(), "stimulation");
  CheckSize(world_action, task_->spec().act_dim, "world_action");
  CheckSize(applied_stim, stim_dim(), "applied_stim");
  if (!task_->episode_active()) {
    throw std::logic_error(task_->spec().id + ": Step called without an active episode; call Reset first");
  }
  CoprocessorStep step;
  step.envelope = brain_.Act(obs_.data(), stim.data(), applied_stim.data(), world_action.data());
  if (step.envelope.changed) ++episode_events_;
  step.result = task_->Step(world_action, obs);
  obs_ = obs;
  return step;
}

namespace {

void WriteVector(nn::BinaryWriter& out, const sim::Vec& v) {
  out.WriteU64(static_cast<uint64_t>(v.size()));
  out.WriteDoubles(v.data(), static_cast<size_t>(v.size()));
}

// Reads a vector written by WriteVector that should have `size` entries.
sim::Vec ReadVector(nn::BinaryReader& in, Eigen::Index size, const char* what) {
  const uint64_t n = in.ReadU64();
  if (n != static_cast<uint64_t>(size)) {
    throw std::runtime_error(in.context() + ": " + what + " has " + std::to_string(n) + " entries, expected " +
                             std::to_string(size));
  }
  sim::Vec v(size);
  in.ReadDoubles(v.data(), static_cast<size_t>(size));
  return v;
}

// The last observation of a saved M-bar or M-hat: what the brain (or f-hat) reads next, in float.
// Refused unless every entry is finite in float; a NaN, an infinity or a double past float's
// range would reach the brain as inf or NaN (then inf * 0 in its masked input weights), and its
// world action would be NaN. (Values a task could not have produced inside that range are not
// caught: no task's observation box is a reliable bound, MyoSuite's is not clipped.)
sim::Vec ReadObservation(nn::BinaryReader& in, Eigen::Index size, const std::string& what = "the observation") {
  sim::Vec obs = ReadVector(in, size, what.c_str());
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!(std::abs(obs[i]) <= std::numeric_limits<float>::max())) {
      throw std::runtime_error(in.context() + ": " + what + "[" + std::to_string(i) +
                               "] should be finite in float, got " + std::to_string(obs[i]));
    }
  }
  return obs;
}

sim::Vec EnvelopeState(const safety::StimEnvelope& envelope) {
  sim::Vec state(envelope.state_size());
  envelope.SaveState(state.data());
  return state;
}

}  // namespace

void CoprocessorMdp::SaveState(nn::BinaryWriter& out) const {
  task_->SaveState(out);
  WriteVector(out, obs_);
  sim::Vec brain_state(brain_.brain().state_size());
  brain_.brain().SaveState(brain_state.data());
  WriteVector(out, brain_state);
  WriteVector(out, EnvelopeState(brain_.envelope()));
  out.WriteU64(static_cast<uint64_t>(episode_events_));
}

void CoprocessorMdp::LoadState(nn::BinaryReader& in) {
  // read and check everything before changing anything but the task
  task_->LoadState(in);
  const sim::Vec obs = ReadObservation(in, obs_.size());
  const sim::Vec brain_state = ReadVector(in, brain_.brain().state_size(), "the brain state");
  const sim::Vec envelope_state = ReadVector(in, brain_.envelope().state_size(), "the envelope state");
  const long events = in.ReadCounter("the episode's envelope events");
  in.ExpectEnd();
  brain_.brain().RestoreState(brain_state.data());
  brain_.envelope().RestoreState(envelope_state.data());
  obs_ = obs;
  episode_events_ = events;
}

void ModelMdp::SaveState(nn::BinaryWriter& out) const {
  task_->SaveState(out);
  WriteVector(out, state_.head(obs_dim_));
  WriteVector(out, EnvelopeState(envelope_));
  if (action_dim_ > 0) WriteVector(out, state_.segment(obs_dim_, action_dim_));
  if (recording_dim_ > 0) {
    WriteVector(out, state_.tail(recording_dim_));
    WriteVector(out, reset_recording_);
  }
}

void ModelMdp::LoadState(nn::BinaryReader& in) {
  task_->LoadState(in);
  const sim::Vec obs = ReadObservation(in, obs_dim_);
  const sim::Vec envelope_state = ReadVector(in, envelope_.state_size(), "the envelope state");
  sim::Vec previous, recorded, reset_recorded;
  if (action_dim_ > 0) {
    previous = ReadVector(in, action_dim_, "f-hat's previous action");
    for (Eigen::Index j = 0; j < action_dim_; ++j) {
      if (!(std::abs(previous[j]) <= 1.0)) {  // a tanh output; NaN fails too
        throw std::runtime_error(in.context() + ": f-hat's previous action[" + std::to_string(j) +
                                 "] should be in [-1, 1], got " + std::to_string(previous[j]));
      }
    }
  }
  if (recording_dim_ > 0) {
    recorded = ReadObservation(in, recording_dim_, "the recording");
    reset_recorded = ReadObservation(in, recording_dim_, "the reset recording");
  }
  in.ExpectEnd();
  envelope_.RestoreState(envelope_state.data());
  state_.head(obs_dim_) = obs;
  if (action_dim_ > 0) state_.segment(obs_dim_, action_dim_) = previous;
  if (recording_dim_ > 0) {
    state_.tail(recording_dim_) = recorded;
    reset_recording_ = reset_recorded;
  }
}

ModelMdp::ModelMdp(std::unique_ptr<sim::Task> task, nn::Mlp brain_model, safety::EnvelopeSettings envelope,
                   bool previous_action, std::optional<nn::Mlp> recording_model)
    : task_(std::move(task)),
      model_(std::move(brain_model)),
      recording_(std::move(recording_model)),
      obs_dim_(task_->spec().obs_dim),
      action_dim_(previous_action ? task_->spec().act_dim : 0),
      recording_dim_(recording_ ? recording_->output_size() : 0),
      envelope_(model_.input_size() - obs_dim_ - action_dim_ - recording_dim_, envelope),
      state_(sim::Vec::Zero(obs_dim_ + action_dim_ + recording_dim_)),
      reset_recording_(sim::Vec::Zero(recording_dim_)) {
  const sim::TaskSpec& spec = task_->spec();
  if (model_.output_size() != spec.act_dim || model_.settings().output != nn::Activation::kTanh) {
    throw std::invalid_argument("the brain model should output " + std::to_string(spec.act_dim) +
                                " actions through tanh for task " + spec.id);
  }
  if (recording_ && (recording_->input_size() != model_.input_size() || recording_dim_ != stim_dim())) {
    throw std::invalid_argument("the recording model should map f-hat's " + std::to_string(model_.input_size()) +
                                " inputs to one value per electrode (" + std::to_string(stim_dim()) + "), not " +
                                std::to_string(recording_->input_size()) + " to " + std::to_string(recording_dim_));
  }
  input_.resize(1, model_.input_size());
}

nn::Mlp& ModelMdp::recording_model() {
  if (!recording_) throw std::logic_error("this M-hat has no recording model");
  return *recording_;
}

void ModelMdp::set_reset_recording(const Eigen::Ref<const sim::Vec>& recorded) {
  if (!recording_) throw std::invalid_argument("this M-hat has no recording model to start from a recording");
  CheckSize(recorded, recording_dim_, "the reset recording");
  if (!recorded.allFinite()) throw std::invalid_argument("the reset recording is not finite");
  reset_recording_ = recorded;
}

void ModelMdp::Reset(uint64_t seed, Eigen::Ref<sim::Vec> obs) {
  task_->Reset(seed, obs);
  envelope_.Reset();
  state_.head(obs_dim_) = obs;
  state_.segment(obs_dim_, action_dim_).setZero();
  state_.tail(recording_dim_) = reset_recording_;
}

CoprocessorStep ModelMdp::Step(const Eigen::Ref<const sim::Vec>& stim, Eigen::Ref<sim::Vec> obs,
                               Eigen::Ref<sim::Vec> world_action, Eigen::Ref<sim::Vec> applied_stim) {
  const sim::TaskSpec& spec = task_->spec();
  CheckSize(stim, stim_dim(), "stimulation");
  CheckSize(world_action, spec.act_dim, "world_action");
  CheckSize(applied_stim, stim_dim(), "applied_stim");
  CoprocessorStep step;
  step.envelope = envelope_.Apply(stim.data(), applied_stim.data());
  const int state_dim = static_cast<int>(state_.size());
  for (int i = 0; i < state_dim; ++i) input_(0, i) = static_cast<float>(state_[i]);
  for (int k = 0; k < stim_dim(); ++k) input_(0, state_dim + k) = static_cast<float>(applied_stim[k]);
  const nn::Matrix& unit = model_.Forward(input_, ws_);
  bool finite = true;
  for (int j = 0; j < spec.act_dim; ++j) {
    world_action[j] = spec.act_low[j] + 0.5 * (unit(0, j) + 1.0) * (spec.act_high[j] - spec.act_low[j]);
    finite &= std::isfinite(world_action[j]);
  }
  const nn::Matrix* recorded = recording_ ? &recording_->Forward(input_, recording_ws_) : nullptr;
  if (recorded) finite &= recorded->allFinite();
  if (!finite) {
    // a model that overflows must not reach the task (which would refuse the action) or a buffer
    step.model_nonfinite = true;
    step.result.truncated = true;
    obs = state_.head(obs_dim_);
    return step;
  }
  step.result = task_->Step(world_action, obs);
  state_.head(obs_dim_) = obs;
  for (int j = 0; j < action_dim_; ++j) state_[obs_dim_ + j] = unit(0, j);
  for (int k = 0; k < recording_dim_; ++k) state_[obs_dim_ + action_dim_ + k] = (*recorded)(0, k);
  return step;
}

}  // namespace copac
