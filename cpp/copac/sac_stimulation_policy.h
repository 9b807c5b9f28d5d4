// The SAC coprocessor baseline (docs/spec.md §9): Soft Actor-Critic acting directly on M-bar, its action
// the stimulation. The learner works in [-1, 1]^stim_dim; the policy maps that to the
// envelope's box [-amplitude, amplitude]^stim_dim and learns from the stimulation the brain
// received, mapped back. Stable-Baselines3's schedule: uniformly random stimulation for the
// first learning_starts real steps, then one gradient step per real step (settings.gradient_steps)
// once more than learning_starts transitions are stored. Every step it learns from is a real
// patient step, so the online protocol's episode budget is its whole budget.
#pragma once

#include <vector>

#include "copac/stimulation_policy.h"
#include "rl/sac.h"
#include "safety/stim_envelope.h"

namespace copac {

struct SacStimulationCounters {
  long real_steps = 0;  // transitions stored
  long updates = 0;     // gradient steps
  long episodes = 0;    // online episodes ended
  rl::SacUpdateStats last_update;
};

// The last update's statistics in checkpoints (also MBPO's).
void WriteSacUpdateStats(nn::BinaryWriter& out, const rl::SacUpdateStats& stats);
void ReadSacUpdateStats(nn::BinaryReader& in, rl::SacUpdateStats& stats);

class SacStimulationPolicy : public StimulationPolicy {
 public:
  // amplitude from `envelope` (validated); settings.seed seeds the networks, exploration and
  // minibatches. Throws std::invalid_argument on dimensions below 1 or bad settings.
  SacStimulationPolicy(int obs_dim, int stim_dim, const safety::EnvelopeSettings& envelope, rl::SacSettings settings);

  // training: random during the warm-up, then a sample of the squashed Gaussian; otherwise
  // tanh(mean) (deterministic, no RNG draw). No heap allocation after the first call.
  void Act(const double* obs, bool training, double* stim) override;
  // Stores (obs, applied_stim / amplitude, reward, next_obs, terminated) and takes the due
  // gradient steps. Throws std::runtime_error on a non-finite reward or next observation,
  // before anything is stored.
  void Observe(const Transition& step) override;
  void EndEpisode() override { ++counters_.episodes; }
  int obs_dim() const override { return sac_.obs_dim(); }
  int stim_dim() const override { return sac_.act_dim(); }
  // SAC's networks, optimisers, temperature, RNG and replay buffer, and the counters.
  void SaveState(nn::BinaryWriter& out) const override;
  void LoadState(nn::BinaryReader& in) override;

  double amplitude() const { return amplitude_; }
  const SacStimulationCounters& counters() const { return counters_; }
  rl::Sac& sac() { return sac_; }

 private:
  static int CheckedDim(int dim, const char* name);

  double amplitude_;
  rl::Sac sac_;
  SacStimulationCounters counters_;
  std::vector<double> unit_;  // scratch: the applied stimulation in [-1, 1] units
};

}  // namespace copac
