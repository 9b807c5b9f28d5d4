#include "copac/copac_agent.h"
#include "base/field_check.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace copac {

void CopacSettings::Validate() const {
  model.Validate();
  calibration.Validate();
  const FieldCheck check("CopacSettings");
  check.Require(IsStimSearch(search), "search", "a registered stimulation search (" + StimSearchNameList() + ")",
                "'" + search + "'");
  check.Require(grid_points >= 2, "grid_points", ">= 2", grid_points);
  check.Require(collection_noise >= 0 && collection_noise <= 10, "collection_noise", "in [0, 10]", collection_noise);
  check.Require(target_grid_points >= 2, "target_grid_points", ">= 2", target_grid_points);
}

SettingsRecord CopacSettings::Record() const {
  SettingsRecord r;
  r.Add("search", search).Add("grid_points", grid_points);
  r.Add("target_grid_points", target_grid_points).Add("q_update", q_update).Add("random_collection", random_collection);
  r.Add("collection_noise", collection_noise);
  r.Nest("model", model.Record()).Nest("calibration", calibration.Record());
  return r;
}

CopacSettings CopacSettings::ForMethod(const std::string& method) {
  CopacSettings s;
  if (method == "copac-no-qupdate") {
    s.q_update = false;
  } else if (method == "copac-random") {
    s.q_update = false;
    s.random_collection = true;
  } else if (method != "copac") {
    throw std::invalid_argument("CopAC's method should be 'copac', 'copac-no-qupdate' or 'copac-random', got '" +
                                method + "'");
  }
  return s;
}

CopacAgent::CopacAgent(const sim::TaskSpec& spec, int stim_dim, const nn::Mlp& q1, const nn::Mlp& q2,
                       std::unique_ptr<sim::Task> model_task, safety::EnvelopeSettings envelope, CopacSettings settings,
                       uint64_t seed)
    : spec_(spec),
      stim_dim_(stim_dim),
      amplitude_((envelope.Validate(), envelope.amplitude)),
      settings_((settings.Validate(), std::move(settings))),
      rng_(seed),
      model_(spec.obs_dim, stim_dim, spec.act_low, spec.act_high, settings_.model, rng_(), learns_recording()),
      q_{q1, q2} {
  if (stim_dim < 1) throw std::invalid_argument("CopacAgent: stim_dim should be >= 1, got " + std::to_string(stim_dim));
  for (const nn::Mlp& q : q_) {
    if (q.input_size() != spec.obs_dim + spec.act_dim || q.output_size() != 1) {
      throw std::invalid_argument("CopacAgent: a world critic maps " + std::to_string(q.input_size()) + " inputs to " +
                                  std::to_string(q.output_size()) + " outputs; task " + spec.id + " needs " +
                                  std::to_string(spec.obs_dim + spec.act_dim) + " (obs, act) -> 1");
    }
  }
  search_ = MakeStimSearch(settings_.search, spec.obs_dim, stim_dim, amplitude_, settings_.grid_points);
  if (settings_.q_update) {
    if (!model_task) throw std::invalid_argument("CopacAgent: Q calibration needs a task instance for M-hat");
    if (model_task->spec().id != spec.id) {
      throw std::invalid_argument("CopacAgent: the M-hat task is " + model_task->spec().id + ", not " + spec.id);
    }
    target_search_ = MakeStimSearch(settings_.search, spec.obs_dim, stim_dim, amplitude_, settings_.target_grid_points);
    std::optional<nn::Mlp> recording;
    if (learns_recording()) recording = model_.recording_net();
    model_mdp_ = std::make_unique<ModelMdp>(std::move(model_task), model_.net(), envelope,
                                            settings_.model.previous_action, std::move(recording));
    calibration_ = std::make_unique<QCalibration>(spec.obs_dim, q1, q2, settings_.calibration, rng_());
  }
  obs_.resize(spec.obs_dim);
  next_obs_.resize(spec.obs_dim);
  action_.resize(spec.act_dim);
  unit_.resize(spec.act_dim);
  next_unit_.resize(spec.act_dim);
  stim_.resize(stim_dim);
  next_stim_.resize(stim_dim);
  applied_.resize(stim_dim);
  previous_unit_ = sim::Vec::Zero(spec.act_dim);
  recorded_ = sim::Vec::Zero(settings_.model.recorded ? stim_dim : 0);
  reset_recorded_ = recorded_;
  model_state_ = sim::Vec::Zero(model_.state_dim());
  awaiting_percept_ = reads_percepts();
  noise_.resize(stim_dim);
}

const sim::Vec& CopacAgent::ModelState(const double* obs) {
  for (int i = 0; i < spec_.obs_dim; ++i) model_state_[i] = obs[i];
  int at = spec_.obs_dim;
  if (settings_.model.previous_action) {
    model_state_.segment(at, spec_.act_dim) = previous_unit_;
    at += spec_.act_dim;
  }
  if (settings_.model.recorded) model_state_.segment(at, stim_dim_) = recorded_;
  return model_state_;
}

void CopacAgent::Act(const double* obs, bool training, double* stim) {
  if (reads_percepts()) {
    // without Perceive f-hat would read a stale action or recording and decide wrongly, silently
    if (awaiting_percept_) {
      throw std::logic_error(
          "CopacAgent: f-hat reads the previous world action or the recording, so call perceive (Perceive) after "
          "every reset and every step (run_episode and evaluate do)");
    }
    awaiting_percept_ = true;
  }
  if (training && settings_.random_collection) {
    for (int k = 0; k < stim_dim_; ++k) stim[k] = amplitude_ * (2.0 * copac::UniformFloat(rng_) - 1.0);
    return;
  }
  search_->Argmax(ModelState(obs).data(), model_.net(), q_[0], q_[1], stim);
  if (training && settings_.collection_noise > 0) {
    FillStandardNormal(rng_, noise_.data(), stim_dim_);
    const double sigma = settings_.collection_noise * amplitude_;
    for (int k = 0; k < stim_dim_; ++k) stim[k] = std::clamp(stim[k] + sigma * noise_[k], -amplitude_, amplitude_);
  }
}

void CopacAgent::Perceive(const Percept& percept) {
  if (!reads_percepts()) return;
  if (settings_.model.recorded && !percept.episode_over) {
    if (percept.recorded == nullptr || percept.recorded_size != stim_dim_) {
      throw std::invalid_argument("CopacAgent: f-hat reads the recording of " + std::to_string(stim_dim_) +
                                  " electrodes, perceived " +
                                  (percept.recorded ? std::to_string(percept.recorded_size) : std::string("none")) +
                                  " (a modular RNN brain records; an MLP brain does not)");
    }
    for (int k = 0; k < stim_dim_; ++k) {
      if (!std::isfinite(percept.recorded[k])) throw std::invalid_argument("CopacAgent: the recording is not finite");
      recorded_[k] = percept.recorded[k];
    }
    if (percept.world_action == nullptr) reset_recorded_ = recorded_;  // what M-hat's episodes start from
  }
  if (model_.awaits_recording()) {
    // the recording after the last kept step: the recording model's target; after an episode's
    // last step too, which f-hat never reads
    if (percept.recorded == nullptr || percept.recorded_size != stim_dim_ || percept.world_action == nullptr) {
      throw std::invalid_argument("CopacAgent: the step it observed awaits the recording after it (" +
                                  std::to_string(stim_dim_) + " electrodes)");
    }
    model_.AddRecording(percept.recorded);
  }
  if (percept.world_action == nullptr || percept.episode_over) {
    previous_unit_.setZero();  // a reset, or the end: the next episode starts from zero
  } else {
    for (int j = 0; j < spec_.act_dim; ++j) {
      if (!std::isfinite(percept.world_action[j])) {
        throw std::invalid_argument("CopacAgent: the perceived world action is not finite");
      }
    }
    ToUnit(percept.world_action, previous_unit_.data());
  }
  awaiting_percept_ = false;
}

void CopacAgent::Observe(const Transition& step) {
  model_.Add(ModelState(step.obs).data(), step.applied_stim, step.world_action);
  ++counters_.real_steps;
  if (model_.FitDue(++step_in_episode_)) FitModel();
}

void CopacAgent::FitModel() {
  const auto start = std::chrono::steady_clock::now();
  const FitReport fit = model_.Fit();
  counters_.model_fit_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  counters_.last_model_loss = fit.loss;
  counters_.model_fits_not_converged += !fit.converged;
  ++counters_.model_fits;
}

void CopacAgent::EndEpisode() {
  if (model_.FitDueAtEnd(step_in_episode_)) FitModel();  // the calibration phase uses f-hat as it is now
  ++episodes_;
  step_in_episode_ = 0;
  if (settings_.q_update && episodes_ >= settings_.calibration.first_episode && model_.size() > 0) CalibrationPhase();
}

namespace {
// 2 added the counters model_fits_not_converged and the searches' unconverged solves, 3 the
// dropped non-finite M-hat transitions and the search by name (a registered search has no fixed
// index), 4 f-hat's recording model and the reset recording (with model.recorded); older states
// still load, with what they lack at 0 (an unfitted recording model).
// (model_fit_s, wall-clock time, is not state: a restored agent must save the same bytes as the
// original; the runner's checkpoint carries it.)
constexpr char kCopacStateTag[] = "CopacAgent/4";
constexpr char kCopacStateTagV3[] = "CopacAgent/3";
constexpr char kCopacStateTagV2[] = "CopacAgent/2";
constexpr char kCopacStateTagV1[] = "CopacAgent/1";

std::string LegacySearchName(int32_t index) {
  constexpr const char* kNames[] = {"grid", "gradient", "cem", "lbfgs"};
  return index >= 0 && index < 4 ? kNames[index] : "unknown (" + std::to_string(index) + ")";
}
}  // namespace

void CopacAgent::SaveState(nn::BinaryWriter& out) const {
  out.WriteString(kCopacStateTag);
  // the options that change what the state means: a resumed agent must have the same ones
  out.WriteString(settings_.search);
  out.WriteU32(settings_.q_update ? 1 : 0);
  out.WriteU32(settings_.random_collection ? 1 : 0);
  out.WriteString(copac::SaveRng(rng_));
  model_.Serialize(out);
  for (const nn::Mlp& q : q_) q.Serialize(out);
  out.WriteU32(calibration_ ? 1 : 0);
  if (calibration_) calibration_->Serialize(out);
  out.WriteI32(step_in_episode_);
  out.WriteI32(episodes_);
  out.WriteU32(warmed_up_ ? 1 : 0);
  for (long count : {counters_.real_steps, counters_.model_fits, counters_.model_fits_not_converged,
                     counters_.model_steps, counters_.calibration_fits}) {
    out.WriteU64(static_cast<uint64_t>(count));
  }
  out.WriteF64(counters_.last_model_loss);
  out.WriteF64(counters_.last_calibration_loss);
  out.WriteU64(static_cast<uint64_t>(search_->not_converged()));
  out.WriteU64(static_cast<uint64_t>(target_search_ ? target_search_->not_converged() : 0));
  out.WriteU64(static_cast<uint64_t>(counters_.dropped_nonfinite));
  if (learns_recording()) {
    out.WriteU64(static_cast<uint64_t>(stim_dim_));
    out.WriteDoubles(reset_recorded_.data(), static_cast<size_t>(stim_dim_));
  }
}

void CopacAgent::LoadState(nn::BinaryReader& in) {
  const std::string tag = in.ReadString();
  const bool v1 = tag == kCopacStateTagV1, v2 = tag == kCopacStateTagV2, v3 = tag == kCopacStateTagV3;
  if (tag != kCopacStateTag && !v1 && !v2 && !v3) {
    throw std::runtime_error(in.context() + ": holds the state of '" + tag + "', not of a CopAC agent ('" +
                             kCopacStateTag + "')");
  }
  // /1 and /2 saved the search as its index among the four built-in ones
  const std::string search = v1 || v2 ? LegacySearchName(in.ReadI32()) : in.ReadString();
  const bool q_update = in.ReadU32() != 0, random_collection = in.ReadU32() != 0;
  auto differs = [&in](const char* option, const std::string& saved, const std::string& now) {
    throw std::runtime_error(in.context() + ": the checkpoint's agent has " + option + " = " + saved + ", this one " +
                             now);
  };
  if (search != settings_.search) differs("search", search, settings_.search);
  if (q_update != settings_.q_update)
    differs("q_update", q_update ? "true" : "false", settings_.q_update ? "true" : "false");
  if (random_collection != settings_.random_collection) {
    differs("random_collection", random_collection ? "true" : "false", settings_.random_collection ? "true" : "false");
  }
  rng_ = copac::LoadRng(in.ReadString(), in.context());
  model_.Deserialize(in, /*legacy=*/v1 || v2 || v3);
  for (nn::Mlp& q : q_) q.DeserializeParameters(in, "critic");
  const bool has_calibration = in.ReadU32() != 0;
  if (has_calibration != static_cast<bool>(calibration_)) {
    throw std::runtime_error(in.context() + ": the checkpoint's agent " + (has_calibration ? "has" : "has no") +
                             " Q calibration state, this one " + (calibration_ ? "calibrates" : "does not"));
  }
  if (calibration_) calibration_->Deserialize(in);
  step_in_episode_ = in.ReadI32();
  episodes_ = in.ReadI32();
  warmed_up_ = in.ReadU32() != 0;
  // checked: a negative M-hat step count would make the next warm-up run for ever (found by
  // fuzz_policy_state), and a counter at its type's maximum overflows at the next step
  counters_.real_steps = in.ReadCounter("the real step count");
  counters_.model_fits = in.ReadCounter("the model fit count");
  counters_.model_fits_not_converged = v1 ? 0 : in.ReadCounter("the count of model fits that did not converge");
  counters_.model_steps = in.ReadCounter("the M-hat step count");
  counters_.calibration_fits = in.ReadCounter("the calibration fit count");
  counters_.last_model_loss = in.ReadF64();
  counters_.last_calibration_loss = in.ReadF64();
  if (!v1) {
    search_->set_not_converged(in.ReadCounter("the acting search's unconverged solves"));
    const long target = in.ReadCounter("the target search's unconverged solves");
    if (target_search_) target_search_->set_not_converged(target);
  }
  counters_.dropped_nonfinite = v1 || v2 ? 0 : in.ReadCounter("the dropped non-finite M-hat transitions");
  reset_recorded_.setZero();
  if (learns_recording() && !(v1 || v2 || v3)) {
    if (in.ReadU64() != static_cast<uint64_t>(stim_dim_)) {
      throw std::runtime_error(in.context() + ": the reset recording should have " + std::to_string(stim_dim_) +
                               " values");
    }
    in.ReadDoubles(reset_recorded_.data(), static_cast<size_t>(stim_dim_));
    if (!reset_recorded_.allFinite()) throw std::runtime_error(in.context() + ": the reset recording is not finite");
  }
  const int32_t most = std::numeric_limits<int32_t>::max() - 1;
  if (step_in_episode_ < 0 || step_in_episode_ > most || episodes_ < 0 || episodes_ > most) {
    throw std::runtime_error(in.context() + ": the episode counters (step " + std::to_string(step_in_episode_) +
                             ", episode " + std::to_string(episodes_) + ") should be in [0, 2^31 - 2]");
  }
}

long CopacAgent::search_not_converged() const {
  // without Q calibration there is no target search
  return search_->not_converged() + (target_search_ ? target_search_->not_converged() : 0);
}

void CopacAgent::Finish() {
  if (model_.size() > 0) FitModel();
}

void CopacAgent::ToUnit(const double* world_action, double* unit) const {
  for (int j = 0; j < spec_.act_dim; ++j) {
    unit[j] = 2.0 * (world_action[j] - spec_.act_low[j]) / (spec_.act_high[j] - spec_.act_low[j]) - 1.0;
  }
}

void CopacAgent::CalibrationPhase() {
  // M-hat runs the task through the current f_hat; each phase fits on its own data
  model_mdp_->brain_model().SetParameters(model_.net().parameters());
  if (learns_recording()) {
    model_mdp_->recording_model().SetParameters(model_.recording_net().parameters());
    model_mdp_->set_reset_recording(reset_recorded_);
  }
  calibration_->Clear();
  const QCalibrationSettings& cal = settings_.calibration;
  if (!warmed_up_) {
    // an episode that yields no transition (MuJoCo unstable at once) would never finish the warm-up
    while (counters_.model_steps < cal.warmup_steps) {
      if (ModelEpisode(false, cal.warmup_steps - counters_.model_steps) == 0) break;
    }
    warmed_up_ = true;
  }
  for (int e = 0; e < cal.episodes_per_phase; ++e) ModelEpisode(true, spec_.max_episode_steps);
}

long CopacAgent::ModelEpisode(bool fit, long max_steps) {
  model_mdp_->Reset(rng_(), obs_);
  long kept = 0;
  for (long t = 0; t < max_steps; ++t) {
    // f-hat's input: the observation, and its own last action if it reads one (model_state)
    search_->Argmax(model_mdp_->model_state().data(), model_.net(), q_[0], q_[1], stim_.data());
    const CoprocessorStep step = model_mdp_->Step(stim_, next_obs_, action_, applied_);
    if (step.result.unstable) break;  // MuJoCo reset itself: the transition is void
    if (step.model_nonfinite) {
      ++counters_.dropped_nonfinite;
      break;
    }
    ToUnit(action_.data(), unit_.data());
    // c' = argmax at s' with the critics of now, stored like the reference does
    const sim::Vec& next_state = model_mdp_->model_state();
    target_search_->Argmax(next_state.data(), model_.net(), q_[0], q_[1], next_stim_.data());
    model_.PredictUnit(next_state.data(), next_stim_.data(), next_unit_.data());
    if (!next_unit_.allFinite()) {  // a NaN target would reach every critic's fit
      ++counters_.dropped_nonfinite;
      break;
    }
    calibration_->Add(obs_.data(), unit_.data(), step.result.reward, next_obs_.data(), next_unit_.data(),
                      step.result.terminated);
    ++kept;
    ++counters_.model_steps;
    if (fit && counters_.model_steps % settings_.calibration.fit_period == 0) {
      counters_.last_calibration_loss = calibration_->Fit(q_[0], q_[1]).loss;
      ++counters_.calibration_fits;
    }
    if (step.result.terminated || step.result.truncated) break;
    obs_ = next_obs_;
  }
  return kept;
}

}  // namespace copac
