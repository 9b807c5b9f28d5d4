#include "copac/sac_stimulation_policy.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace copac {

int SacStimulationPolicy::CheckedDim(int dim, const char* name) {
  if (dim < 1)
    throw std::invalid_argument(std::string("SacStimulationPolicy: ") + name + " should be >= 1, got " +
                                std::to_string(dim));
  return dim;
}

SacStimulationPolicy::SacStimulationPolicy(int obs_dim, int stim_dim, const safety::EnvelopeSettings& envelope,
                                           rl::SacSettings settings)
    : amplitude_((envelope.Validate(), envelope.amplitude)),
      sac_(CheckedDim(obs_dim, "obs_dim"), CheckedDim(stim_dim, "stim_dim"), std::move(settings)),
      unit_(stim_dim) {}

void SacStimulationPolicy::Act(const double* obs, bool training, double* stim) {
  if (!training) {
    sac_.Act(obs, /*deterministic=*/true, stim);
  } else if (counters_.real_steps < sac_.settings().learning_starts) {
    sac_.RandomAction(stim);
  } else {
    sac_.Act(obs, /*deterministic=*/false, stim);
  }
  for (int k = 0; k < stim_dim(); ++k) stim[k] *= amplitude_;
}

void SacStimulationPolicy::Observe(const Transition& step) {
  bool finite = std::isfinite(step.reward);
  for (int i = 0; i < obs_dim(); ++i) finite = finite && std::isfinite(step.next_obs[i]);
  if (!finite) {
    throw std::runtime_error("SacStimulationPolicy: a non-finite reward or next observation at real step " +
                             std::to_string(counters_.real_steps) + "; it was not stored");
  }
  // what the brain received, which the envelope may have changed, in the learner's units
  for (int k = 0; k < stim_dim(); ++k) unit_[k] = step.applied_stim[k] / amplitude_;
  sac_.Observe(step.obs, unit_.data(), step.reward, step.next_obs, step.terminated);
  ++counters_.real_steps;
  if (counters_.real_steps <= sac_.settings().learning_starts) return;
  for (int g = 0; g < sac_.settings().gradient_steps; ++g) {
    counters_.last_update = sac_.Update();
    ++counters_.updates;
  }
}

namespace {
constexpr char kSacStateTag[] = "SacStimulationPolicy/1";
}  // namespace

void WriteSacUpdateStats(nn::BinaryWriter& out, const rl::SacUpdateStats& stats) {
  for (double v : {stats.critic_loss, stats.actor_loss, stats.alpha, stats.entropy}) out.WriteF64(v);
}

void ReadSacUpdateStats(nn::BinaryReader& in, rl::SacUpdateStats& stats) {
  for (double* v : {&stats.critic_loss, &stats.actor_loss, &stats.alpha, &stats.entropy}) *v = in.ReadF64();
}

void SacStimulationPolicy::SaveState(nn::BinaryWriter& out) const {
  WriteStateHead(out, kSacStateTag, amplitude_);
  sac_.Serialize(out, /*with_buffer=*/true);
  for (long count : {counters_.real_steps, counters_.updates, counters_.episodes}) {
    out.WriteU64(static_cast<uint64_t>(count));
  }
  WriteSacUpdateStats(out, counters_.last_update);
}

void SacStimulationPolicy::LoadState(nn::BinaryReader& in) {
  ReadStateHead(in, kSacStateTag, "a SAC stimulation policy", amplitude_);
  sac_.Deserialize(in);
  counters_.real_steps = in.ReadCounter("the real step count");
  counters_.updates = in.ReadCounter("the update count");
  counters_.episodes = in.ReadCounter("the episode count");
  ReadSacUpdateStats(in, counters_.last_update);
}

}  // namespace copac
