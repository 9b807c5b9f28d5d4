// The brain model f-hat of docs/spec.md §5: an MLP (obs, stim) -> 64 -> 32 -> 8 -> act with tanh
// output, fitted to every real transition (world action scaled to [-1, 1] by the task's box).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/settings_record.h"
#include "copac/lm_fit.h"
#include "copac/minibatch_fit.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "base/random.h"

namespace copac {

// How f_hat is fitted: docs/spec.md §5's Adam schedule (the default) or Levenberg-Marquardt (lm_fit.h).
enum class BrainModelFitter { kAdam, kLm };
// "adam" or "lm"; throws std::invalid_argument listing these otherwise.
BrainModelFitter ParseBrainModelFitter(const std::string& name);
const char* BrainModelFitterName(BrainModelFitter fitter);

struct BrainModelSettings {
  BrainModelFitter fitter = BrainModelFitter::kAdam;
  std::vector<int> hidden = {64, 32, 8};  // ReLU layers
  float lr = 5e-3f;                       // Adam, fresh for every fit (weights warm-started)
  int batch_size = 64;
  int max_epochs = 75;
  int patience = 10;              // stop when the mean epoch loss improved by less than
  double min_improvement = 1e-3;  // min_improvement over the last `patience` epochs
  int fit_period = 10;            // refit after every fit_period-th step of an episode
  int min_transitions = 5;        // ... once this many transitions are kept
  // f-hat also reads, after the observation (docs/spec.md §11.8): the world action of the step
  // before in [-1, 1] units (zero at an episode's first step), and the electrodes' recording of M1
  // (one value per electrode, so stim_dim). A recurrent brain's action depends on its hidden state,
  // of which both tell part.
  bool previous_action = false;
  bool recorded = false;
  LmFitSettings lm;  // the lm fitter's (lr .. min_improvement are Adam's)
  void Validate() const;
  // The fields in order, for config files (base/settings_record.h).
  SettingsRecord Record() const;
};

class BrainModel {
 public:
  // With `learn_recording` (needs settings.recorded) a second MLP of f-hat's inputs and widths
  // (linear output) also learns the recording after each step, so that M-hat can feed f-hat a
  // recording of its own and Q calibration can run (docs/spec.md §11.8); without Q calibration
  // nothing would use it.
  BrainModel(int obs_dim, int stim_dim, std::vector<double> act_low, std::vector<double> act_high,
             BrainModelSettings settings, uint64_t seed, bool learn_recording = false);

  // Keeps one real transition: the model state (state_dim: the observation, then the previous
  // world action in [-1, 1] units and the recording, as the settings ask), the stimulation the brain received
  // and the world action it produced (task units). Throws std::invalid_argument on non-finite values.
  void Add(const double* state, const double* stim, const double* world_action);
  size_t size() const { return targets_.size() / act_dim_; }
  // With the recording model: the recording (stim_dim) perceived after the last kept transition's
  // step, its target. Throws std::logic_error when no transition awaits one
  // and std::invalid_argument on non-finite values.
  void AddRecording(const double* recorded);
  bool awaits_recording() const { return recording_net_ && recording_targets_.size() / stim_dim_ < size(); }
  // Fits on everything kept so far (docs/spec.md §5's schedule: fresh Adam, shuffled minibatches,
  // early stop; or the lm fitter), then the recording model, with Adam on the same schedule, on
  // the transitions whose recording has come. Throws std::logic_error with no data.
  FitReport Fit();
  // The lm fitter's account of the last fit (meaningful after an lm fit only).
  const LmFitReport& last_lm_report() const { return last_lm_; }
  const BrainModelSettings& settings() const { return settings_; }
  // docs/spec.md §5's schedule: whether to fit after step `step_in_episode` (counted from 1) of a real
  // episode; a fit after the last episode is the caller's.
  bool FitDue(int step_in_episode) const;
  // Whether an episode that ended after `steps_in_episode` steps left transitions unfitted (its last
  // step was not a fit step, as when an injured Inverted Double Pendulum falls before step 10), so
  // that the caller fits at its end (docs/spec.md §12).
  bool FitDueAtEnd(int steps_in_episode) const;

  // f-hat(state, stim) in [-1, 1] units (act_dim), for one input (state: state_dim). No allocation.
  void PredictUnit(const double* state, const double* stim, double* unit_action);

  // f-hat as a standalone MLP file (nn::Mlp::Save: checksummed, written atomically); the file
  // copac::controller::Controller loads. The critics read f-hat's [-1, 1] units, so the action
  // box is not needed to act and is not stored.
  void Save(const std::string& path) const { net_.Save(path); }
  // The parameters, the RNG and every kept transition (checkpoints; the optimiser is fresh
  // for every fit, so there is none to keep). Deserialize checks the dimensions and layer sizes
  // against this model's and throws std::runtime_error naming what differs.
  // The recording model and its targets follow if there is one, unless `legacy` (a state
  // saved before the recording model existed: it starts unfitted, with no targets).
  void Serialize(nn::BinaryWriter& out) const;
  void Deserialize(nn::BinaryReader& in, bool legacy = false);

  nn::Mlp& net() { return net_; }
  const nn::Mlp& net() const { return net_; }
  // (state, stim) -> the recording after the step; only with learn_recording (throws
  // std::logic_error otherwise)
  const nn::Mlp& recording_net() const;
  double last_recording_loss() const { return last_recording_loss_; }
  int obs_dim() const { return obs_dim_; }
  // f-hat's state input: obs_dim, + act_dim with settings.previous_action, + stim_dim with .recorded
  int state_dim() const { return state_dim_; }
  int stim_dim() const { return stim_dim_; }
  int act_dim() const { return act_dim_; }

 private:
  // docs/spec.md §5's Adam schedule on `net`: the first n rows of inputs_ against `targets`
  // (`width` per row), mean squared error, minibatches drawn from `rng`.
  FitReport FitWithAdam(nn::Mlp& net, const std::vector<float>& targets, int width, long n, copac::Rng& rng);

  int obs_dim_, stim_dim_, act_dim_, state_dim_;
  std::vector<double> low_, high_;
  BrainModelSettings settings_;
  nn::Mlp net_;
  std::optional<nn::Mlp> recording_net_;
  copac::Rng rng_;
  // the recording model's own stream (drawn from f-hat's initialisation), so that f-hat's fits
  // are the same with and without it
  copac::Rng recording_rng_;
  std::vector<float> inputs_, targets_;   // row-major, one transition per row
  std::vector<float> recording_targets_;  // stim_dim per row, for the first rows of inputs_
  double last_recording_loss_ = 0.0;
  LmFitReport last_lm_;
  nn::MlpWorkspace ws_, predict_ws_;
  nn::Matrix batch_in_, batch_target_, grad_, one_;
};

}  // namespace copac
