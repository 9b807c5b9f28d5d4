// The MBPO coprocessor baseline (docs/spec.md §9; Janner et al. 2019 on mbrl-lib's defaults): SAC acting
// directly on M-bar's stimulation, trained only on short rollouts of a learned dynamics model of
// M-bar (state, stimulation -> state change, reward) started from real states.
//
// Per real step of an online episode:
//   1. the transition is stored in the real buffer (the model's data);
//   2. every model_train_period real steps the model is refitted (MbpoModel::Fit); the first fit
//      is at real step model_train_period, and until then the policy acts uniformly at random.
//      Those random steps are patient steps inside the episode budget: unlike the original
//      (5000 free exploration steps) nothing happens outside it;
//   3. once the model is fitted: rollouts_per_step model rollouts of the current horizon, each
//      from a real state drawn uniformly from the real buffer, each on one elite drawn uniformly
//      (fixed for the rollout), actions sampled from SAC's actor, next state and reward sampled
//      from the member's Gaussian, ended by the task's termination rule (copac/termination.h);
//      every rollout step goes to SAC's replay buffer, which is the model buffer (a FIFO of
//      sac.buffer_size transitions). A prediction with a non-finite value is dropped (the
//      rollout ends there) and counted, never stored;
//   4. updates_per_step SAC gradient steps on model data (once it holds a minibatch).
// The original and mbrl-lib roll out rollouts_per_step x model_train_period states at once after
// each fit; doing rollouts_per_step every step is the same number, keeps every real step's cost
// the same and lets the starts include the newest real states.
//
// The horizon schedule: floor of the line from (horizon_min_epoch, horizon_min) to
// (horizon_max_epoch, horizon_max), constant outside, at the current epoch (1-based). An
// "epoch" here is one real episode. mbrl-lib's epoch is 1000 real steps, written for million-step
// runs; with 25 patient episodes that would be 5 epochs on Pendulum (200-step episodes) and 1.25
// on Reacher (50), so the schedule would say nothing about episodes. Counting episodes puts the
// schedule on the same axis as the budget and the evaluation curve. With the schedule of docs/spec.md §9
// (1 -> 15 between epochs 20 and 150) the horizon is still 1 through episode 25 (1 + 14 * 5 / 130
// rounds down): a 25-episode budget ends before MBPO's long rollouts begin, which is what the
// baseline gets under the paper's budget.
#pragma once

#include <string>
#include <vector>

#include "base/settings_record.h"
#include "copac/mbpo_model.h"
#include "copac/stimulation_policy.h"
#include "copac/termination.h"
#include "rl/sac.h"
#include "safety/stim_envelope.h"

namespace copac {

// SAC as MBPO uses it: 512-512, fixed alpha 0.2, targets updated every 4 gradient steps, no
// warm-up of its own (the policy decides when to act randomly), a 400k-transition model buffer.
rl::SacSettings MbpoSacSettings();

struct MbpoSettings {
  MbpoModelSettings model;
  rl::SacSettings sac = MbpoSacSettings();
  int model_train_period = 250;  // real steps between model fits (and before the first)
  int rollouts_per_step = 400;
  int updates_per_step = 40;
  int horizon_min = 1, horizon_max = 15;
  int horizon_min_epoch = 20, horizon_max_epoch = 150;
  long real_buffer_size = 100000;  // real transitions the model keeps
  uint64_t seed = 0;               // seeds SAC (overriding sac.seed), the model and the rollouts
  void Validate() const;
  // The fields in order, for config files (base/settings_record.h).
  SettingsRecord Record() const;
  // The schedule's horizon at a (1-based) epoch.
  int HorizonAt(long epoch) const;
};

struct MbpoCounters {
  long real_steps = 0;
  long episodes = 0;
  long model_fits = 0;
  long model_steps = 0;        // model transitions stored in the model buffer
  long dropped_nonfinite = 0;  // model predictions dropped for a non-finite value
  long updates = 0;            // SAC gradient steps
  int horizon = 1;             // the rollout horizon at the current epoch
  ModelFitStats last_fit;
  rl::SacUpdateStats last_update;
};

class MbpoStimulationPolicy : public StimulationPolicy {
 public:
  // task_id selects the termination rule; amplitude from `envelope` (validated). Throws
  // std::invalid_argument on bad dimensions, settings or an unknown task.
  MbpoStimulationPolicy(const std::string& task_id, int obs_dim, int stim_dim, const safety::EnvelopeSettings& envelope,
                        MbpoSettings settings);

  // training: uniform random until the first model fit, then a sample of SAC's squashed
  // Gaussian; otherwise tanh(mean). No heap allocation after the first call.
  void Act(const double* obs, bool training, double* stim) override;
  // Steps 1-4 above. Throws std::runtime_error on a non-finite reward or observation (nothing stored).
  void Observe(const Transition& step) override;
  void EndEpisode() override;
  int obs_dim() const override { return obs_dim_; }
  int stim_dim() const override { return stim_dim_; }
  // The model (MbpoModel::Serialize), SAC with its replay buffer (the model buffer), the rollout
  // RNG and the counters.
  void SaveState(nn::BinaryWriter& out) const override;
  void LoadState(nn::BinaryReader& in) override;

  // One real step's model rollouts (step 3; needs a fitted model) and SAC updates (step 4).
  // Public for the benchmark and the tests. Neither allocates after its first call.
  void Rollouts();
  void Updates();
  int HorizonAt(long epoch) const { return settings_.HorizonAt(epoch); }

  double amplitude() const { return amplitude_; }
  const MbpoSettings& settings() const { return settings_; }
  const MbpoCounters& counters() const { return counters_; }
  MbpoModel& model() { return model_; }
  rl::Sac& sac() { return sac_; }

 private:
  static int CheckedDim(int dim, const char* name);

  MbpoSettings settings_;
  int obs_dim_, stim_dim_;
  double amplitude_;
  TerminationFn terminated_;
  MbpoModel model_;
  rl::Sac sac_;
  copac::Rng rng_;  // rollouts: elites, start states, actor and model noise
  MbpoCounters counters_;

  // scratch, sized in the constructor
  std::vector<double> unit_;  // the applied stimulation in [-1, 1] units
  std::vector<int> offsets_, counts_;
  std::vector<char> alive_;
  nn::Matrix obs_, x_, eps_;
  rl::PolicySample sample_;
  nn::EnsembleWorkspace ws_;
  std::vector<double> o_, a_, o_next_;
  std::vector<float> next_row_;
};

}  // namespace copac
