// The inverse-brain-model baseline (docs/spec.md §8): f_hat^-1(s, a) -> c, an MLP 64-32-8 with tanh
// output scaled to the whole stimulation box (the reference capped it at [-1, 1]), fitted on the
// real transitions (observation, world action in [-1, 1] units) -> the stimulation received, on
// f_hat's schedule. It stimulates with c = f_hat^-1(s, pi(s)), pi the healthy world policy's
// deterministic action.
#pragma once

#include "copac/brain_model.h"
#include "copac/stimulation_policy.h"
#include "sim/task.h"

namespace copac {

class InverseModelPolicy : public StimulationPolicy {
 public:
  // world_actor: the world SAC actor, obs -> [mean, log_std] (2 x act_dim outputs).
  InverseModelPolicy(const sim::TaskSpec& spec, int stim_dim, double amplitude, const nn::Mlp& world_actor,
                     BrainModelSettings settings, uint64_t seed);

  void Act(const double* obs, bool training, double* stim) override;
  void Observe(const Transition& step) override;
  void EndEpisode() override;
  int obs_dim() const override { return spec_.obs_dim; }
  int stim_dim() const override { return stim_dim_; }
  // The inverse model (parameters, RNG, transitions) and the step count; the world actor is fixed.
  void SaveState(nn::BinaryWriter& out) const override;
  void LoadState(nn::BinaryReader& in) override;
  void Finish();

  BrainModel& inverse_model() { return inverse_; }

 private:
  sim::TaskSpec spec_;
  int stim_dim_;
  double amplitude_;
  nn::Mlp actor_;
  BrainModel inverse_;  // a regressor with tanh output: (obs, unit action) -> stimulation box
  int step_in_episode_ = 0;
  nn::Matrix actor_in_;
  nn::MlpWorkspace actor_ws_;
  sim::Vec unit_, stim_unit_;
};

}  // namespace copac
