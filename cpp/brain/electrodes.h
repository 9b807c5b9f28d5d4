// Stimulating electrodes on a line of units (after Bryan, Jiang & Rao 2023). An electrode
// layout is data: each electrode's weights over the units (which units its current reaches,
// and how much) and a temporal kernel that spreads each pulse over the following steps:
//   buffer += gain * W c;  s = buffer;  buffer *= (1 - decay).
// Layouts come from Gaussian centres and a width (the presets of docs/spec.md §3.2), from explicit unit
// lists, or from any non-negative weight matrix; placements chosen after an injury (on
// surviving units, or where a probe found the largest response) are built in Python on top.
#pragma once

#include <string>
#include <vector>

#include "nn/types.h"

namespace copac::brain {

// Evenly spaced Gaussian electrodes: centres c_k = k n / (K + 1), k = 1..K.
struct ElectrodeSettings {
  int count = 2;       // K electrodes (= stim_dim)
  double sigma = 0.1;  // Gaussian width, in units of the unit index
  double decay = 1.0;  // the buffer keeps (1 - decay) of itself per step; 1 = one step only
  void Validate() const;
};

// Presets of docs/spec.md §3.2: "icml" (K = stim_dim, sigma 0.1, decay 1: each electrode drives one
// unit, units 33 and 67 for K = 2) and "bryan" (K = 16, sigma 2.175, decay 0.3).
ElectrodeSettings ElectrodePreset(const std::string& name, int stim_dim);

// What K electrodes on a line of n units do, as data.
struct ElectrodeLayout {
  nn::Matrix weights;  // n x K; column k: electrode k's weight on each unit, >= 0, summing to 1
  double gain = 1.0;   // current per unit of stimulation
  double decay = 1.0;  // the buffer keeps (1 - decay) of itself per step; 1 = one step only
  int units() const { return static_cast<int>(weights.rows()); }
  int count() const { return static_cast<int>(weights.cols()); }
  // Throws std::invalid_argument naming the field, the bound and the value.
  void Validate() const;
};

// Gaussian electrodes at `centres` (unit-index coordinates, in [0, n - 1]) of width sigma:
// weights phi((i - c_k) / sigma), normalised to sum 1 per electrode; an electrode so narrow that
// every weight underflows drives its nearest unit.
ElectrodeLayout GaussianLayout(int n_units, const std::vector<double>& centres, double sigma, double gain,
                               double decay);
// The evenly spaced layout of `settings` (gain 1); for the presets, bit for bit the electrodes
// this library had before layouts were data.
ElectrodeLayout EvenLayout(int n_units, const ElectrodeSettings& settings);
// Electrode k drives the units units[k] (distinct, in [0, n)) with equal weight.
ElectrodeLayout UnitListLayout(int n_units, const std::vector<std::vector<int>>& units, double gain, double decay);
// Any non-negative, finite n x K matrix with no all-zero column, each column scaled to sum 1.
ElectrodeLayout WeightLayout(nn::Matrix weights, double gain, double decay);

class Electrodes {
 public:
  // n_units: length of the line (100 M1 units).
  Electrodes(int n_units, ElectrodeSettings settings);
  explicit Electrodes(ElectrodeLayout layout);

  // Clears the temporal buffer (start of an episode).
  void Reset();
  // Adds gain * weights * stim (K values) to the buffer, writes the buffer to current (n_units),
  // then decays the buffer. A stimulation acts in the step it is given. No allocation.
  void Step(const double* stim, Eigen::Ref<Eigen::VectorXf> current);
  // The same step on a buffer the caller owns (n_units), leaving this object's buffer as it is.
  void StepOn(const double* stim, Eigen::Ref<Eigen::VectorXf> buffer, Eigen::Ref<Eigen::VectorXf> current);

  // n_units x K; column k is electrode k's weights, summing to 1.
  const nn::Matrix& weights() const { return layout_.weights; }
  const ElectrodeLayout& layout() const { return layout_; }
  int count() const { return layout_.count(); }
  int units() const { return layout_.units(); }
  // What the next step starts from: the current carried over from earlier pulses.
  const Eigen::VectorXf& buffer() const { return buffer_; }
  Eigen::VectorXf& mutable_buffer() { return buffer_; }

 private:
  ElectrodeLayout layout_;
  Eigen::VectorXf buffer_;
  Eigen::VectorXf stim_;
};

}  // namespace copac::brain
