// Stimulating electrodes on a line of units (after Bryan, Jiang & Rao 2023): K electrodes with
// Gaussian spatial weights over the units, and a temporal kernel that spreads each pulse over
// the following steps.
#pragma once

#include <string>

#include "nn/types.h"

namespace copac::brain {

struct ElectrodeSettings {
  int count = 2;         // K electrodes (= stim_dim)
  double sigma = 0.1;    // Gaussian width, in units of the unit index
  double decay = 1.0;    // the buffer keeps (1 - decay) of itself per step; 1 = one step only
  void Validate() const;
};

// Presets of SPEC 3.2: "icml" (K = stim_dim, sigma 0.1, decay 1: each electrode drives one
// unit, units 33 and 67 for K = 2) and "bryan" (K = 16, sigma 2.175, decay 0.3).
ElectrodeSettings ElectrodePreset(const std::string& name, int stim_dim);

class Electrodes {
 public:
  // n_units: length of the line (100 M1 units).
  Electrodes(int n_units, ElectrodeSettings settings);

  // Clears the temporal buffer (start of an episode).
  void Reset();
  // Adds weights * stim (K values) to the buffer, writes the buffer to current (n_units), then
  // decays the buffer. A stimulation acts in the step it is given. No allocation.
  void Step(const double* stim, Eigen::Ref<Eigen::VectorXf> current);

  // n_units x K; column k is electrode k's weights, summing to 1.
  const nn::Matrix& weights() const { return weights_; }
  const ElectrodeSettings& settings() const { return settings_; }
  int count() const { return settings_.count; }

 private:
  ElectrodeSettings settings_;
  nn::Matrix weights_;
  Eigen::VectorXf buffer_;
  Eigen::VectorXf stim_;
};

}  // namespace copac::brain
