// The CopAC agent (the paper's Algorithm 1, online phase) and its ablations (docs/spec.md §5-8):
// acts by the stimulation argmax of min(Q1, Q2)(s, f_hat(s, c)), fits f_hat on every real
// transition, and after each real episode (from the fourth on) calibrates Q on M-hat rollouts.
//   CopAC:                    q_update = true
//   CopAC -Q update:          q_update = false
//   CopAC -Q update -Q max:   q_update = false, random_collection = true (evaluation still argmax)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "base/settings_record.h"
#include "copac/brain_model.h"
#include "copac/coprocessor.h"
#include "copac/q_calibration.h"
#include "copac/stim_search.h"
#include "copac/stimulation_policy.h"
#include "base/random.h"

namespace copac {

struct CopacSettings {
  std::string search = "gradient";  // acting and Q targets: a name in StimSearchNames()
  int grid_points = 100;            // per dimension, acting (grid search)
  int target_grid_points = 50;      // per dimension, Q targets (grid search)
  bool q_update = true;
  bool random_collection = false;
  // Gaussian noise added to the argmax while collecting, its std a fraction of the amplitude (then
  // clipped to the box): data in which f-hat can tell what stimulation does (docs/spec.md §11.8).
  // 0 is the paper's collection.
  double collection_noise = 0.0;
  BrainModelSettings model;
  QCalibrationSettings calibration;
  void Validate() const;  // this struct's fields and the nested settings; names the field
  // The fields in order, the nested settings under "model." and "calibration."
  // (base/settings_record.h).
  SettingsRecord Record() const;
  // The defaults of one of CopAC's variants: "copac", "copac-no-qupdate" (no Q calibration) or
  // "copac-random" (no Q calibration, uniformly random stimulation while collecting). Throws
  // std::invalid_argument listing them for any other name.
  static CopacSettings ForMethod(const std::string& method);
};

// What the agent has done, for logs and tests.
struct CopacCounters {
  long real_steps = 0;
  long model_fits = 0;
  long model_fits_not_converged = 0;  // lm fits Ceres ended without converging (kept their best weights)
  // wall-clock seconds spent in f-hat's fits (the fitters' cost in a run); like the run's wall_s
  // it is not part of the agent's state: the runner's checkpoint carries it across a resume
  double model_fit_s = 0.0;
  long model_steps = 0;        // M-hat steps
  long dropped_nonfinite = 0;  // M-hat transitions dropped: f-hat's action or next prediction not finite
  long calibration_fits = 0;
  double last_model_loss = 0.0;
  double last_calibration_loss = 0.0;
};

class CopacAgent : public StimulationPolicy {
 public:
  // spec: the world task's dimensions and action box. q1, q2: the world critics (copied; the
  // agent calibrates its copies). model_task: a separate instance of the task for M-hat, needed
  // when settings.q_update (nullptr otherwise). Throws std::invalid_argument on bad settings,
  // mismatched critics or a stimulation dimension below 1.
  CopacAgent(const sim::TaskSpec& spec, int stim_dim, const nn::Mlp& q1, const nn::Mlp& q2,
             std::unique_ptr<sim::Task> model_task, safety::EnvelopeSettings envelope, CopacSettings settings,
             uint64_t seed);

  void Act(const double* obs, bool training, double* stim) override;
  void Observe(const Transition& step) override;
  // With settings.model.previous_action or .recorded: keeps what f-hat reads at the next decision
  // (the world action, zero after a reset; the recording), and with .recorded hands the recording
  // after an observed step to the recording model. Act refuses to decide before it has been told
  // since its last decision; Perceive throws std::invalid_argument if the recording it needs is
  // missing or of another size.
  void Perceive(const Percept& percept) override;
  void EndEpisode() override;
  int obs_dim() const override { return spec_.obs_dim; }
  int stim_dim() const override { return stim_dim_; }
  // f-hat (parameters, RNG, transitions), both critics as calibrated, the calibration's target
  // critics, RNG and data, the agent's RNG, episode count, warm-up flag and counters, and with
  // a recording model the recording at the last reset. M-hat needs nothing: each calibration phase
  // copies f-hat (and the recording model and reset recording) into it and resets its task from
  // a seed drawn from the agent's RNG. The searches keep no state between decisions.
  void SaveState(nn::BinaryWriter& out) const override;
  void LoadState(nn::BinaryReader& in) override;

  // The fit after the last episode (docs/spec.md §5).
  void Finish();

  BrainModel& brain_model() { return model_; }
  // Searches (acting and Q targets) whose solver ended without converging: L-BFGS only.
  long search_not_converged() const;
  const nn::Mlp& critic(int i) const { return q_[i]; }
  const CopacCounters& counters() const { return counters_; }
  const CopacSettings& settings() const { return settings_; }

 private:
  void FitModel();  // one fit of f-hat, counted and timed in counters_
  void CalibrationPhase();
  // One M-hat episode of at most max_steps steps; fits Q every fit_period M-hat steps if `fit`.
  // Returns the transitions it kept.
  long ModelEpisode(bool fit, long max_steps);
  void ToUnit(const double* world_action, double* unit) const;
  // f-hat's state at observation `obs`: obs, then what the settings add (the previous world
  // action, the recording), as last perceived.
  const sim::Vec& ModelState(const double* obs);
  bool reads_percepts() const { return settings_.model.previous_action || settings_.model.recorded; }
  // f-hat's recording model (BrainModel's learn_recording) serves M-hat only: Q calibration
  bool learns_recording() const { return settings_.model.recorded && settings_.q_update; }

  sim::TaskSpec spec_;
  int stim_dim_;
  double amplitude_;
  CopacSettings settings_;
  copac::Rng rng_;
  BrainModel model_;
  nn::Mlp q_[2];
  std::unique_ptr<StimSearch> search_, target_search_;
  std::unique_ptr<ModelMdp> model_mdp_;
  std::unique_ptr<QCalibration> calibration_;
  sim::Vec previous_unit_, recorded_, model_state_;  // the last perceived; f-hat's input
  sim::Vec reset_recorded_;                          // the recording perceived at the last reset
  bool awaiting_percept_;                            // f-hat reads percepts and none has come since the last decision
  int step_in_episode_ = 0;
  int episodes_ = 0;
  bool warmed_up_ = false;
  CopacCounters counters_;
  sim::Vec obs_, next_obs_, action_, unit_, next_unit_, stim_, next_stim_, applied_;
  std::vector<float> noise_;  // stim_dim: collection_noise's draw
};

}  // namespace copac
