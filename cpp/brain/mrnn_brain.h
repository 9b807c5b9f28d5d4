// The modular RNN brain of the MyoSuite tasks: a (possibly lesioned) ModularRnn stimulated
// through electrodes on its M1 units, acting once per environment step.
#pragma once

#include "brain/brain.h"
#include "brain/electrodes.h"
#include "brain/modular_rnn.h"

namespace copac::brain {

class MrnnBrain : public Brain {
 public:
  // Copies `rnn` (lesion it before or through rnn()); electrodes lie on its M1 units.
  MrnnBrain(const ModularRnn& rnn, std::vector<double> act_low, std::vector<double> act_high,
            ElectrodeSettings electrodes);

  int obs_dim() const override { return rnn_.obs_dim(); }
  int act_dim() const override { return rnn_.act_dim(); }
  int stim_dim() const override { return electrodes_.count(); }
  void Reset(uint64_t seed) override;
  void Act(const double* obs, const double* stim, double* action) override;

  ModularRnn& rnn() { return rnn_; }
  const ModularRnn& rnn() const { return rnn_; }
  const Electrodes& electrodes() const { return electrodes_; }
  const Eigen::VectorXf& state() const { return x_; }   // x, all units
  const Eigen::VectorXf& rates() const { return r_; }   // r = max(0, tanh x)
  const Eigen::VectorXf& current() const { return s_; } // the last stimulation current into M1

 private:
  ModularRnn rnn_;
  Electrodes electrodes_;
  Eigen::VectorXf x_, r_, s_;
  std::vector<double> unit_action_;
};

}  // namespace copac::brain
