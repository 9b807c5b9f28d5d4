// Q calibration (docs/spec.md §7, the paper's eq. 3): regress both world critics on transitions of M-hat
// towards y = r + gamma * (1 - terminated) * min(Q1', Q2')(s', f_hat(s', c')), c' the argmax at s',
// so that Q values the world actions stimulation can actually realise. Target critics start as
// the world critics and follow them by Polyak averaging after every gradient step.
#pragma once

#include <vector>

#include "base/settings_record.h"
#include "copac/brain_model.h"
#include "nn/mlp.h"
#include "base/random.h"

namespace copac {

struct QCalibrationSettings {
  int warmup_steps = 500;      // M-hat steps collected once, before the first fit
  int episodes_per_phase = 5;  // M-hat episodes after each real episode
  // M-hat steps between fits. docs/spec.md §7 and the reference say 50; that many fits over-train the
  // critics (Pendulum: worse than no calibration; Swimmer: the policy collapses after episode
  // 15), while 1000 is no worse than no calibration on Pendulum and better on Swimmer.
  int fit_period = 1000;
  int first_episode = 4;  // phases follow real episodes e >= first_episode (the reference: e > 3)
  double gamma = 0.99;
  float lr = 1e-4f;  // Adam, fresh for every fit
  int batch_size = 64;
  int max_epochs = 50;
  int patience = 10;  // early stop as for f_hat
  double min_improvement = 1e-3;
  double tau = 1e-3;      // target update after every gradient step
  void Validate() const;  // throws std::invalid_argument naming the field
  // The fields in order, for config files (base/settings_record.h).
  SettingsRecord Record() const;
};

class QCalibration {
 public:
  // Critics map (obs_dim observations, act_dim actions) to a value; targets start as copies.
  QCalibration(int obs_dim, const nn::Mlp& q1, const nn::Mlp& q2, QCalibrationSettings settings, uint64_t seed);

  // One M-hat transition. Actions are f_hat's [-1, 1] outputs: at (s, c) and at (s', c').
  // Throws std::invalid_argument on non-finite values.
  void Add(const double* obs, const double* action, double reward, const double* next_obs, const double* next_action,
           bool terminated);
  // Forgets the transitions (each phase fits on its own M-hat data, as the reference does).
  void Clear();
  size_t size() const { return rewards_.size(); }

  // Fits q1 and q2 on the kept transitions; returns epochs run and the last epoch's mean loss.
  FitReport Fit(nn::Mlp& q1, nn::Mlp& q2);

  // The target critics, the RNG and the kept transitions (checkpoints; the optimiser is fresh
  // for every fit). Deserialize throws std::runtime_error on other dimensions or layer sizes.
  void Serialize(nn::BinaryWriter& out) const;
  void Deserialize(nn::BinaryReader& in);

  const QCalibrationSettings& settings() const { return settings_; }
  const nn::Mlp& target(int i) const { return target_[i]; }

 private:
  QCalibrationSettings settings_;
  int obs_dim_, act_dim_;
  nn::Mlp target_[2];
  copac::Rng rng_;
  std::vector<float> inputs_, next_inputs_, rewards_, not_done_;  // row-major per transition
  nn::Matrix batch_in_, batch_next_, y_, grad_;
  nn::MlpWorkspace ws_[2], target_ws_[2];
};

}  // namespace copac
