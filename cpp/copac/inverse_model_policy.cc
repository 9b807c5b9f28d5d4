#include "copac/inverse_model_policy.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace copac {

InverseModelPolicy::InverseModelPolicy(const sim::TaskSpec& spec, int stim_dim, double amplitude,
                                       const nn::Mlp& world_actor, BrainModelSettings settings, uint64_t seed)
    : spec_(spec),
      stim_dim_(stim_dim),
      amplitude_(amplitude),
      actor_(world_actor),
      inverse_(spec.obs_dim, spec.act_dim, std::vector<double>(stim_dim, -amplitude),
               std::vector<double>(stim_dim, amplitude), std::move(settings), seed) {
  if (world_actor.input_size() != spec.obs_dim || world_actor.output_size() != 2 * spec.act_dim) {
    throw std::invalid_argument("InverseModelPolicy: the world actor maps " + std::to_string(world_actor.input_size()) +
                                " -> " + std::to_string(world_actor.output_size()) + "; task " + spec.id +
                                " needs obs " + std::to_string(spec.obs_dim) + " -> 2 x " +
                                std::to_string(spec.act_dim));
  }
  if (!(amplitude > 0)) throw std::invalid_argument("InverseModelPolicy: amplitude should be positive");
  actor_in_.resize(1, spec.obs_dim);
  unit_.resize(spec.act_dim);
  stim_unit_.resize(stim_dim);
}

void InverseModelPolicy::Act(const double* obs, bool /*training*/, double* stim) {
  for (int i = 0; i < spec_.obs_dim; ++i) actor_in_(0, i) = static_cast<float>(obs[i]);
  const nn::Matrix& out = actor_.Forward(actor_in_, actor_ws_);
  for (int j = 0; j < spec_.act_dim; ++j) unit_[j] = std::tanh(static_cast<double>(out(0, j)));
  inverse_.PredictUnit(obs, unit_.data(), stim_unit_.data());
  for (int k = 0; k < stim_dim_; ++k) stim[k] = amplitude_ * stim_unit_[k];
}

void InverseModelPolicy::Observe(const Transition& step) {
  for (int j = 0; j < spec_.act_dim; ++j) {
    unit_[j] = 2.0 * (step.world_action[j] - spec_.act_low[j]) / (spec_.act_high[j] - spec_.act_low[j]) - 1.0;
  }
  inverse_.Add(step.obs, unit_.data(), step.applied_stim);
  if (inverse_.FitDue(++step_in_episode_)) inverse_.Fit();
}

void InverseModelPolicy::EndEpisode() {
  if (inverse_.FitDueAtEnd(step_in_episode_)) inverse_.Fit();
  step_in_episode_ = 0;
}

constexpr char kInverseStateTag[] = "InverseModelPolicy/1";

void InverseModelPolicy::SaveState(nn::BinaryWriter& out) const {
  WriteStateHead(out, kInverseStateTag, amplitude_);
  inverse_.Serialize(out);
  out.WriteI32(step_in_episode_);
}

void InverseModelPolicy::LoadState(nn::BinaryReader& in) {
  ReadStateHead(in, kInverseStateTag, "an inverse-model policy", amplitude_);
  inverse_.Deserialize(in);
  step_in_episode_ = in.ReadI32();
  // a step count that could not count one more step (or a negative one) is no saved run's
  if (step_in_episode_ < 0 || step_in_episode_ == std::numeric_limits<int32_t>::max()) {
    throw std::runtime_error(in.context() + ": the step in the episode should be in [0, 2^31 - 2], got " +
                             std::to_string(step_in_episode_));
  }
}

void InverseModelPolicy::Finish() {
  if (inverse_.size() > 0) inverse_.Fit();
}

}  // namespace copac
