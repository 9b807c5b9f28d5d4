#include "controller/controller.h"

#include <cmath>
#include <utility>

#include "controller/model_file.h"

namespace copac::controller {
namespace {

Status Fail(Status status, std::string* error, const std::string& message) {
  if (error) *error = message;
  return status;
}

std::string Num(double v) { return std::to_string(v); }

}  // namespace

Status ControllerSettings::Check(std::string* error) const {
  auto bad = [error](const std::string& field, const std::string& expected, double value) {
    return Fail(Status::kBadSettings, error,
                "ControllerSettings." + field + " should be " + expected + ", got " + Num(value));
  };
  if (stim_dim < 1 || stim_dim > 4096) return bad("stim_dim", "in [1, 4096]", stim_dim);
  if (search.screen < 1 || search.screen > 1 << 16) return bad("search.screen", "in [1, 65536]", search.screen);
  if (search.starts < 1 || search.starts > search.screen) {
    return bad("search.starts", "in [1, search.screen]", search.starts);
  }
  if (search.iterations < 0 || search.iterations > 1 << 16) {
    return bad("search.iterations", "in [0, 65536]", search.iterations);
  }
  if (!(std::isfinite(search.step) && search.step > 0)) return bad("search.step", "positive and finite", search.step);
  // the envelope's own Validate would throw; check the same bounds here
  if (!(std::isfinite(envelope.amplitude) && envelope.amplitude > 0)) {
    return bad("envelope.amplitude", "positive and finite", envelope.amplitude);
  }
  if (!(std::isfinite(envelope.max_slew) && envelope.max_slew >= 0)) {
    return bad("envelope.max_slew", ">= 0 (0 = no limit)", envelope.max_slew);
  }
  if (!(std::isfinite(envelope.charge_budget) && envelope.charge_budget >= 0)) {
    return bad("envelope.charge_budget", ">= 0 (0 = no budget)", envelope.charge_budget);
  }
  return Status::kOk;
}

ControllerFiles WorldCriticFiles(const std::string& models_dir, const std::string& task, const std::string& f_hat) {
  const std::string dir = models_dir + "/world/" + task + "/";
  return {f_hat, dir + "critic0.mlp", dir + "critic1.mlp"};
}

Status Controller::Init(const ControllerSettings& settings, const ControllerFiles& files, std::string* error) {
  ready_ = false;
  const Status ok = settings.Check(error);
  if (ok != Status::kOk) return ok;
  FixedMlp nets[3];
  const std::string* paths[3] = {&files.f_hat, &files.critic0, &files.critic1};
  for (int i = 0; i < 3; ++i) {
    const Status s = LoadMlpFile(*paths[i], &nets[i], error);
    if (s != Status::kOk) return s;
  }
  return Init(settings, std::move(nets[0]), std::move(nets[1]), std::move(nets[2]), error);
}

Status Controller::Init(const ControllerSettings& settings, FixedMlp f_hat, FixedMlp q1, FixedMlp q2,
                        std::string* error) {
  ready_ = false;
  Status status = settings.Check(error);
  if (status != Status::kOk) return status;
  if (f_hat.empty() || q1.empty() || q2.empty()) return Fail(Status::kShapeMismatch, error, "a network is empty");
  // f_hat: (obs, stim) -> act; Q1, Q2: (obs, act) -> 1
  const int act = f_hat.output_size();
  const int obs = q1.input_size() - act;
  const std::string shapes = "f-hat " + std::to_string(f_hat.input_size()) + " -> " + std::to_string(act) +
                             ", critic0 " + std::to_string(q1.input_size()) + " -> " +
                             std::to_string(q1.output_size()) + ", critic1 " + std::to_string(q2.input_size()) +
                             " -> " + std::to_string(q2.output_size());
  if (q1.output_size() != 1 || q2.output_size() != 1) {
    return Fail(Status::kShapeMismatch, error, "critics should have one output (" + shapes + ")");
  }
  if (q2.input_size() != q1.input_size()) {
    return Fail(Status::kShapeMismatch, error, "the two critics should read the same inputs (" + shapes + ")");
  }
  if (obs < 1) return Fail(Status::kShapeMismatch, error, "critics leave no observation inputs (" + shapes + ")");
  if (f_hat.input_size() != obs + settings.stim_dim) {
    return Fail(Status::kShapeMismatch, error,
                "f-hat should read obs_dim " + std::to_string(obs) + " + stim_dim " +
                    std::to_string(settings.stim_dim) + " inputs (" + shapes + ")");
  }
  settings_ = settings;
  obs_dim_ = obs;
  stim_dim_ = settings.stim_dim;
  act_dim_ = act;
  f_hat_ = std::move(f_hat);
  q_[0] = std::move(q1);
  q_[1] = std::move(q2);
  points_.resize(settings.search.screen, stim_dim_);
  FillScreenPoints(settings.search_seed, settings.envelope.amplitude, points_);
  screen_.Resize(&f_hat_, &q_[0], &q_[1], obs_dim_, stim_dim_, settings.search.screen, false);
  climb_.Resize(&f_hat_, &q_[0], &q_[1], obs_dim_, stim_dim_, settings.search.starts, true);
  single_.Resize(&f_hat_, &q_[0], &q_[1], obs_dim_, stim_dim_, 1, false);
  single_c_.resize(1, stim_dim_);
  scratch_.Resize(settings.search, stim_dim_);
  raw_.assign(stim_dim_, 0.0);
  not_finite_.assign(stim_dim_, std::nan(""));
  envelope_.emplace(stim_dim_, settings.envelope);  // settings checked: does not throw
  ready_ = true;
  // warm-up at the zero observation
  std::vector<double> obs0(obs_dim_, 0.0);
  Rehearse(obs0.data());
  return Status::kOk;
}

Status Controller::Step(const double* obs, double* stim, StepReport* report) noexcept {
  if (!ready_) {
    for (int k = 0; k < settings_.stim_dim; ++k) stim[k] = 0.0;
    return Status::kNotInitialised;
  }
  bool finite = true;
  for (int k = 0; k < obs_dim_; ++k) finite &= std::isfinite(obs[k]);
  if (!finite) {
    // a non-finite request takes the envelope's own fallback: zero at once, counted as an event
    const safety::EnvelopeReport r = envelope_->Apply(not_finite_.data(), stim);
    if (report) *report = {0.0f, r.changed};
    return Status::kNonFiniteObservation;
  }
  const float value = Search(obs);
  const safety::EnvelopeReport r = envelope_->Apply(raw_.data(), stim);
  if (report) *report = {value, r.changed};
  return Status::kOk;
}

Status Controller::Rehearse(const double* obs) noexcept {
  if (!ready_) return Status::kNotInitialised;
  for (int k = 0; k < obs_dim_; ++k) {
    if (!std::isfinite(obs[k])) return Status::kNonFiniteObservation;
  }
  Search(obs);
  return Status::kOk;
}

float Controller::Search(const double* obs) noexcept {
  screen_.SetState(obs);
  climb_.SetState(obs);
  return ScreenedAscent(settings_.search, settings_.envelope.amplitude, points_, screen_, climb_, scratch_,
                        raw_.data());
}

Status Controller::Objective(const double* obs, const double* stim, float* value) noexcept {
  if (!ready_) return Status::kNotInitialised;
  for (int k = 0; k < stim_dim_; ++k) single_c_(0, k) = static_cast<float>(stim[k]);
  single_.SetState(obs);
  single_.Evaluate(single_c_, /*gradient=*/false);
  *value = single_.value()[0];
  return Status::kOk;
}

void Controller::ResetEpisode() noexcept {
  if (envelope_) envelope_->Reset();
}

size_t Controller::parameter_bytes() const { return f_hat_.bytes() + q_[0].bytes() + q_[1].bytes(); }

size_t Controller::buffer_bytes() const {
  return sizeof(float) * (points_.size() + single_c_.size()) + screen_.bytes() + climb_.bytes() + single_.bytes() +
         scratch_.bytes() +
         sizeof(double) * (raw_.size() + not_finite_.size() + (envelope_ ? envelope_->state_size() : 0));
}

}  // namespace copac::controller
