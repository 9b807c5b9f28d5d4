#include "copac/mbpo_stimulation_policy.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "copac/sac_stimulation_policy.h"

namespace copac {
namespace {

// distinct streams from one run seed
constexpr uint64_t kModelStream = 0x9e3779b97f4a7c15ULL;
constexpr uint64_t kRolloutStream = 0xbf58476d1ce4e5b9ULL;

rl::SacSettings SeededSac(rl::SacSettings sac, uint64_t seed) {
  sac.seed = seed;
  return sac;
}

}  // namespace

rl::SacSettings MbpoSacSettings() {
  rl::SacSettings s;
  s.hidden = {512, 512};
  s.auto_alpha = false;
  s.init_alpha = 0.2f;
  s.target_update_interval = 4;
  s.learning_starts = 0;
  s.gradient_steps = 0;  // unused: the policy calls Update itself
  s.buffer_size = 400000;
  return s;
}

void MbpoSettings::Validate() const {
  model.Validate();
  sac.Validate();
  const FieldCheck check("MbpoSettings");
  check.Require(model_train_period >= 5, "model_train_period", ">= 5", model_train_period);
  check.Require(rollouts_per_step >= 0, "rollouts_per_step", ">= 0", rollouts_per_step);
  check.Require(updates_per_step >= 0, "updates_per_step", ">= 0", updates_per_step);
  check.Require(horizon_min >= 1, "horizon_min", ">= 1", horizon_min);
  check.Require(horizon_max >= horizon_min, "horizon_max", ">= horizon_min = " + std::to_string(horizon_min),
                horizon_max);
  check.Require(horizon_max_epoch > horizon_min_epoch, "horizon_max_epoch",
                "> horizon_min_epoch = " + std::to_string(horizon_min_epoch), horizon_max_epoch);
  check.Require(real_buffer_size >= model_train_period, "real_buffer_size",
                ">= model_train_period = " + std::to_string(model_train_period), real_buffer_size);
}

SettingsRecord MbpoSettings::Record() const {
  SettingsRecord r;
  r.Add("members", model.members).Add("elites", model.elites).Add("model_hidden", model.hidden);
  r.Add("model_lr", model.lr).Add("weight_decay", model.weight_decay).Add("model_batch_size", model.batch_size);
  r.Add("holdout_ratio", model.holdout_ratio).Add("patience", model.patience).Add("max_epochs", model.max_epochs);
  r.Add("model_train_period", model_train_period).Add("rollouts_per_step", rollouts_per_step);
  r.Add("updates_per_step", updates_per_step).Add("horizon", std::vector<int>{horizon_min, horizon_max});
  r.Add("horizon_epochs", std::vector<int>{horizon_min_epoch, horizon_max_epoch}).Add("epoch", "one real episode");
  r.Add("real_buffer_size", real_buffer_size).Add("sac_hidden", sac.hidden).Add("sac_batch_size", sac.batch_size);
  r.Add("sac_lr", sac.lr).Add("model_buffer_size", sac.buffer_size).Add("alpha", sac.init_alpha);
  r.Add("target_update_interval", sac.target_update_interval).Add("threads", sac.threads).Add("seed", seed);
  return r;
}

int MbpoStimulationPolicy::CheckedDim(int dim, const char* name) {
  if (dim < 1)
    throw std::invalid_argument(std::string("MbpoStimulationPolicy: ") + name + " should be >= 1, got " +
                                std::to_string(dim));
  return dim;
}

MbpoStimulationPolicy::MbpoStimulationPolicy(const std::string& task_id, int obs_dim, int stim_dim,
                                             const safety::EnvelopeSettings& envelope, MbpoSettings settings)
    : settings_((settings.Validate(), std::move(settings))),
      obs_dim_(CheckedDim(obs_dim, "obs_dim")),
      stim_dim_(CheckedDim(stim_dim, "stim_dim")),
      amplitude_((envelope.Validate(), envelope.amplitude)),
      terminated_(TerminationFor(task_id, obs_dim)),
      model_(obs_dim, stim_dim, settings_.real_buffer_size, settings_.model, settings_.seed ^ kModelStream),
      sac_(obs_dim, stim_dim, SeededSac(settings_.sac, settings_.seed)),
      rng_(settings_.seed ^ kRolloutStream),
      unit_(stim_dim) {
  settings_.sac.seed = settings_.seed;
  const int r = settings_.rollouts_per_step, m = settings_.model.members;
  offsets_.assign(m + 1, 0);
  counts_.assign(m, 0);
  alive_.assign(r, 0);
  obs_.resize(r, obs_dim);
  x_.resize(r, obs_dim + stim_dim);
  eps_.resize(r, obs_dim + 1);
  sample_.noise.resize(r, stim_dim);
  model_.ensemble().Reserve(ws_, r);
  o_.resize(obs_dim);
  a_.resize(stim_dim);
  o_next_.resize(obs_dim);
  next_row_.resize(obs_dim);
  counters_.horizon = HorizonAt(1);
}

int MbpoSettings::HorizonAt(long epoch) const {
  const MbpoSettings& s = *this;
  if (epoch <= s.horizon_min_epoch) return s.horizon_min;
  const double t = std::min(1.0, static_cast<double>(epoch - s.horizon_min_epoch) /
                                     static_cast<double>(s.horizon_max_epoch - s.horizon_min_epoch));
  return static_cast<int>(std::floor(s.horizon_min + t * (s.horizon_max - s.horizon_min)));
}

void MbpoStimulationPolicy::Act(const double* obs, bool training, double* stim) {
  if (!training) {
    sac_.Act(obs, /*deterministic=*/true, stim);
  } else if (!model_.fitted()) {
    sac_.RandomAction(stim);
  } else {
    sac_.Act(obs, /*deterministic=*/false, stim);
  }
  for (int k = 0; k < stim_dim_; ++k) stim[k] *= amplitude_;
}

void MbpoStimulationPolicy::Observe(const Transition& step) {
  bool finite = std::isfinite(step.reward);
  for (int i = 0; i < obs_dim_; ++i) finite = finite && std::isfinite(step.obs[i]) && std::isfinite(step.next_obs[i]);
  if (!finite) {
    throw std::runtime_error("MbpoStimulationPolicy: a non-finite reward or observation at real step " +
                             std::to_string(counters_.real_steps) + "; it was not stored");
  }
  for (int k = 0; k < stim_dim_; ++k) unit_[k] = step.applied_stim[k] / amplitude_;
  model_.Add(step.obs, unit_.data(), step.reward, step.next_obs);
  ++counters_.real_steps;
  if (counters_.real_steps % settings_.model_train_period == 0) {
    counters_.last_fit = model_.Fit();
    ++counters_.model_fits;
  }
  if (!model_.fitted()) return;
  Rollouts();
  Updates();
}

void MbpoStimulationPolicy::EndEpisode() {
  ++counters_.episodes;
  counters_.horizon = HorizonAt(counters_.episodes + 1);
}

void MbpoStimulationPolicy::Rollouts() {
  if (!model_.fitted()) throw std::logic_error("MbpoStimulationPolicy::Rollouts before the first model fit");
  const int r = settings_.rollouts_per_step, m = settings_.model.members, d = obs_dim_;
  if (r == 0) return;
  const std::vector<int>& elites = model_.elites();
  // a uniform elite per rollout: with i.i.d. start states only the counts matter, so the rows are
  // laid out grouped by member (the ensemble's batched layout) and each group gets its starts
  std::fill(counts_.begin(), counts_.end(), 0);
  for (int i = 0; i < r; ++i) ++counts_[elites[copac::UniformIndex(rng_, elites.size())]];
  offsets_[0] = 0;
  for (int e = 0; e < m; ++e) offsets_[e + 1] = offsets_[e] + counts_[e];
  model_.SampleStartStates(r, rng_, obs_);
  std::fill(alive_.begin(), alive_.end(), 1);
  const nn::GaussianEnsemble& ensemble = model_.ensemble();
  for (int h = 0; h < counters_.horizon; ++h) {
    copac::FillStandardNormal(rng_, sample_.noise.data(), sample_.noise.size());
    sac_.actor().Sample(obs_, sample_);
    x_.leftCols(d) = obs_;
    x_.rightCols(stim_dim_) = sample_.action;
    ensemble.Forward(x_, offsets_, ws_);
    copac::FillStandardNormal(rng_, eps_.data(), eps_.size());
    bool any_alive = false;
    for (int i = 0; i < r; ++i) {
      if (!alive_[i]) continue;
      bool finite = true;
      float reward = 0.0f;
      for (int j = 0; j <= d; ++j) {
        const float value = ws_.mean(i, j) + std::exp(0.5f * ws_.logvar(i, j)) * eps_(i, j);
        if (j < d)
          next_row_[j] = obs_(i, j) + value;
        else
          reward = value;
        finite = finite && std::isfinite(j < d ? next_row_[j] : reward);
      }
      if (!finite) {
        ++counters_.dropped_nonfinite;
        alive_[i] = 0;
        continue;
      }
      const bool done = terminated_(next_row_.data());
      for (int j = 0; j < d; ++j) {
        o_[j] = obs_(i, j);
        o_next_[j] = next_row_[j];
        obs_(i, j) = next_row_[j];
      }
      for (int k = 0; k < stim_dim_; ++k) a_[k] = sample_.action(i, k);
      sac_.Observe(o_.data(), a_.data(), reward, o_next_.data(), done);
      ++counters_.model_steps;
      if (done) alive_[i] = 0;
      any_alive = any_alive || !done;
    }
    if (!any_alive) break;
  }
}

void MbpoStimulationPolicy::Updates() {
  if (sac_.buffer().size() < sac_.settings().batch_size) return;
  for (int g = 0; g < settings_.updates_per_step; ++g) {
    counters_.last_update = sac_.Update();
    ++counters_.updates;
  }
}

constexpr char kMbpoStateTag[] = "MbpoStimulationPolicy/1";

void MbpoStimulationPolicy::SaveState(nn::BinaryWriter& out) const {
  WriteStateHead(out, kMbpoStateTag, amplitude_);
  model_.Serialize(out);
  sac_.Serialize(out, /*with_buffer=*/true);
  out.WriteString(copac::SaveRng(rng_));
  for (long count : {counters_.real_steps, counters_.episodes, counters_.model_fits, counters_.model_steps,
                     counters_.dropped_nonfinite, counters_.updates}) {
    out.WriteU64(static_cast<uint64_t>(count));
  }
  out.WriteI32(counters_.horizon);
  WriteSacUpdateStats(out, counters_.last_update);
}

void MbpoStimulationPolicy::LoadState(nn::BinaryReader& in) {
  ReadStateHead(in, kMbpoStateTag, "an MBPO policy", amplitude_);
  model_.Deserialize(in);
  sac_.Deserialize(in);
  rng_ = copac::LoadRng(in.ReadString(), in.context());
  counters_.real_steps = in.ReadCounter("the real step count");
  counters_.episodes = in.ReadCounter("the episode count");
  counters_.model_fits = in.ReadCounter("the model fit count");
  counters_.model_steps = in.ReadCounter("the model step count");
  counters_.dropped_nonfinite = in.ReadCounter("the dropped prediction count");
  counters_.updates = in.ReadCounter("the update count");
  counters_.horizon = in.ReadI32();
  if (counters_.horizon != HorizonAt(counters_.episodes + 1)) {
    throw std::runtime_error(in.context() + ": the saved rollout horizon " + std::to_string(counters_.horizon) +
                             " is not the schedule's after " + std::to_string(counters_.episodes) +
                             " episodes (other horizon settings?)");
  }
  ReadSacUpdateStats(in, counters_.last_update);
  counters_.last_fit = model_.last_fit();
}

}  // namespace copac
