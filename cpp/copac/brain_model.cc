#include "copac/brain_model.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "copac/minibatch_fit.h"

namespace copac {

BrainModelFitter ParseBrainModelFitter(const std::string& name) {
  if (name == "adam") return BrainModelFitter::kAdam;
  if (name == "lm") return BrainModelFitter::kLm;
  throw std::invalid_argument("brain-model fitter should be one of 'adam', 'lm', got '" + name + "'");
}

const char* BrainModelFitterName(BrainModelFitter fitter) { return fitter == BrainModelFitter::kLm ? "lm" : "adam"; }

void BrainModelSettings::Validate() const {
  const FieldCheck check("BrainModelSettings");
  check.RequireWidths("hidden", hidden);
  check.Require(std::isfinite(lr) && lr > 0, "lr", "positive and finite", lr);
  check.Require(batch_size >= 1, "batch_size", ">= 1", batch_size);
  check.Require(max_epochs >= 1, "max_epochs", ">= 1", max_epochs);
  check.Require(patience >= 1, "patience", ">= 1", patience);
  check.Require(min_improvement >= 0, "min_improvement", ">= 0", min_improvement);
  check.Require(fit_period >= 1, "fit_period", ">= 1", fit_period);
  check.Require(min_transitions >= 1, "min_transitions", ">= 1", min_transitions);
  lm.Validate();
}

SettingsRecord BrainModelSettings::Record() const {
  SettingsRecord r;
  r.Add("fitter", std::string(BrainModelFitterName(fitter))).Add("lm_max_iterations", lm.max_iterations);
  r.Add("lm_linear_iterations", lm.linear_iterations).Add("lm_holdout", lm.holdout).Add("lm_patience", lm.patience);
  r.Add("hidden", hidden).Add("lr", lr).Add("batch_size", batch_size).Add("max_epochs", max_epochs);
  r.Add("patience", patience).Add("min_improvement", min_improvement).Add("fit_period", fit_period);
  r.Add("min_transitions", min_transitions).Add("previous_action", previous_action).Add("recorded", recorded);
  return r;
}

BrainModel::BrainModel(int obs_dim, int stim_dim, std::vector<double> act_low, std::vector<double> act_high,
                       BrainModelSettings settings, uint64_t seed, bool learn_recording)
    : obs_dim_(obs_dim),
      stim_dim_(stim_dim),
      act_dim_(static_cast<int>(act_low.size())),
      state_dim_(obs_dim + (settings.previous_action ? act_dim_ : 0) + (settings.recorded ? stim_dim : 0)),
      low_(std::move(act_low)),
      high_(std::move(act_high)),
      settings_((settings.Validate(), std::move(settings))),
      net_(nn::StackedMlp(state_dim_ + stim_dim, settings_.hidden, act_dim_, nn::Activation::kRelu,
                          nn::Activation::kTanh)),
      rng_(seed) {
  if (obs_dim < 1 || stim_dim < 1 || act_dim_ < 1 || high_.size() != low_.size()) {
    throw std::invalid_argument("BrainModel needs positive dimensions and matching action bounds");
  }
  std::mt19937_64 init(rng_());
  net_.InitUniform(init);
  if (learn_recording) {
    if (!settings_.recorded) throw std::invalid_argument("BrainModel: a recording model needs settings.recorded");
    recording_net_.emplace(nn::StackedMlp(state_dim_ + stim_dim, settings_.hidden, stim_dim, nn::Activation::kRelu,
                                          nn::Activation::kIdentity));
    recording_net_->InitUniform(init);
    recording_rng_.seed(init());
  }
  one_.resize(1, state_dim_ + stim_dim);
}

const nn::Mlp& BrainModel::recording_net() const {
  if (!recording_net_) throw std::logic_error("BrainModel: this f-hat learns no recording model");
  return *recording_net_;
}

void BrainModel::Serialize(nn::BinaryWriter& out) const {
  out.WriteI32(obs_dim_);
  out.WriteI32(stim_dim_);
  out.WriteI32(act_dim_);
  net_.Serialize(out);
  out.WriteString(copac::SaveRng(rng_));
  out.WriteFloatVector(inputs_);
  out.WriteFloatVector(targets_);
  if (recording_net_) {
    recording_net_->Serialize(out);
    out.WriteString(copac::SaveRng(recording_rng_));
    out.WriteFloatVector(recording_targets_);
  }
}

void BrainModel::Deserialize(nn::BinaryReader& in, bool legacy) {
  const int obs_dim = in.ReadI32(), stim_dim = in.ReadI32(), act_dim = in.ReadI32();
  if (obs_dim != obs_dim_ || stim_dim != stim_dim_ || act_dim != act_dim_) {
    throw std::runtime_error(in.context() + ": the saved brain model maps (obs " + std::to_string(obs_dim) + ", stim " +
                             std::to_string(stim_dim) + ") -> act " + std::to_string(act_dim) + ", this one (obs " +
                             std::to_string(obs_dim_) + ", stim " + std::to_string(stim_dim_) + ") -> act " +
                             std::to_string(act_dim_));
  }
  net_.DeserializeParameters(in, "brain model");
  rng_ = copac::LoadRng(in.ReadString(), in.context());
  in.ReadFloatVector(inputs_, "the brain model's inputs");
  in.ReadFloatVector(targets_, "the brain model's targets");
  const size_t in_dim = static_cast<size_t>(state_dim_ + stim_dim_);
  if (inputs_.size() % in_dim != 0 || targets_.size() % act_dim_ != 0 ||
      inputs_.size() / in_dim != targets_.size() / act_dim_) {
    throw std::runtime_error(in.context() + ": the brain model's inputs (" + std::to_string(inputs_.size()) +
                             " values) and targets (" + std::to_string(targets_.size()) +
                             ") are not whole transitions of the same count");
  }
  recording_targets_.clear();
  if (recording_net_ && !legacy) {
    recording_net_->DeserializeParameters(in, "recording model");
    recording_rng_ = copac::LoadRng(in.ReadString(), in.context());
    in.ReadFloatVector(recording_targets_, "the recording model's targets");
    if (recording_targets_.size() % stim_dim_ != 0 || recording_targets_.size() / stim_dim_ > size()) {
      throw std::runtime_error(in.context() + ": the recording model's targets (" +
                               std::to_string(recording_targets_.size()) + " values) are not whole recordings of " +
                               std::to_string(stim_dim_) + " for at most the " + std::to_string(size()) +
                               " transitions kept");
    }
  }
}

void BrainModel::Add(const double* state, const double* stim, const double* world_action) {
  for (int i = 0; i < state_dim_; ++i) {
    if (!std::isfinite(state[i])) throw std::invalid_argument("BrainModel::Add: the state (obs) is not finite");
  }
  for (int k = 0; k < stim_dim_; ++k) {
    if (!std::isfinite(stim[k])) throw std::invalid_argument("BrainModel::Add: stimulation is not finite");
  }
  for (int j = 0; j < act_dim_; ++j) {
    if (!std::isfinite(world_action[j])) throw std::invalid_argument("BrainModel::Add: world action is not finite");
  }
  for (int i = 0; i < state_dim_; ++i) inputs_.push_back(static_cast<float>(state[i]));
  for (int k = 0; k < stim_dim_; ++k) inputs_.push_back(static_cast<float>(stim[k]));
  // target: the world action scaled from the task's box to [-1, 1]
  for (int j = 0; j < act_dim_; ++j) {
    targets_.push_back(static_cast<float>(2.0 * (world_action[j] - low_[j]) / (high_[j] - low_[j]) - 1.0));
  }
}

void BrainModel::AddRecording(const double* recorded) {
  if (!awaits_recording()) {
    throw std::logic_error(recording_net_ ? "BrainModel::AddRecording: no kept transition awaits its recording"
                                          : "BrainModel::AddRecording: this f-hat learns no recording model");
  }
  for (int k = 0; k < stim_dim_; ++k) {
    if (!std::isfinite(recorded[k]))
      throw std::invalid_argument("BrainModel::AddRecording: the recording is not finite");
  }
  for (int k = 0; k < stim_dim_; ++k) recording_targets_.push_back(static_cast<float>(recorded[k]));
}

FitReport BrainModel::Fit() {
  const long n = static_cast<long>(size());
  if (n == 0) throw std::logic_error("BrainModel::Fit without data");
  const long recordings = static_cast<long>(recording_targets_.size() / stim_dim_);
  if (recordings > 0) {
    last_recording_loss_ = FitWithAdam(*recording_net_, recording_targets_, stim_dim_, recordings, recording_rng_).loss;
  }
  if (settings_.fitter == BrainModelFitter::kLm) {
    last_lm_ = FitLevenbergMarquardt(net_, inputs_.data(), targets_.data(), n, settings_.lm, rng_);
    FitReport report;
    report.epochs = last_lm_.iterations;
    report.loss = last_lm_.train_loss;
    report.converged = last_lm_.converged;
    return report;
  }
  return FitWithAdam(net_, targets_, act_dim_, n, rng_);
}

FitReport BrainModel::FitWithAdam(nn::Mlp& net, const std::vector<float>& targets, int width, long n, copac::Rng& rng) {
  const int in = state_dim_ + stim_dim_;
  nn::Adam adam(nn::AdamSettings{settings_.lr}, net.parameters().size());
  const FitSchedule schedule{settings_.batch_size, settings_.max_epochs, settings_.patience, settings_.min_improvement};
  return FitMinibatches(n, schedule, rng, [&](const long* rows, long b) {
    GatherRows(inputs_, in, rows, b, batch_in_);
    GatherRows(targets, width, rows, b, batch_target_);
    const nn::Matrix& y = net.Forward(batch_in_, ws_);
    grad_ = y - batch_target_;
    const double loss = grad_.squaredNorm() / static_cast<double>(grad_.size());
    grad_ *= 2.0f / static_cast<float>(grad_.size());
    net.Backward(grad_, ws_, /*input_grad=*/false);
    adam.Step(net.parameters(), net.gradients());
    return loss;
  });
}

bool BrainModel::FitDue(int step_in_episode) const {
  return step_in_episode % settings_.fit_period == 0 && static_cast<int>(size()) >= settings_.min_transitions;
}

bool BrainModel::FitDueAtEnd(int steps_in_episode) const {
  return steps_in_episode % settings_.fit_period != 0 && static_cast<int>(size()) >= settings_.min_transitions;
}

void BrainModel::PredictUnit(const double* state, const double* stim, double* unit_action) {
  for (int i = 0; i < state_dim_; ++i) one_(0, i) = static_cast<float>(state[i]);
  for (int k = 0; k < stim_dim_; ++k) one_(0, state_dim_ + k) = static_cast<float>(stim[k]);
  const nn::Matrix& y = net_.Forward(one_, predict_ws_);
  for (int j = 0; j < act_dim_; ++j) unit_action[j] = y(0, j);
}

}  // namespace copac
