// The modular RNN brain of the MyoSuite tasks: a (possibly lesioned) ModularRnn stimulated
// through electrodes on its M1 units, acting once per environment step. The same electrodes
// record: RecordedActivity is the electrode-weighted M1 rates (an extension of the paper, which
// only stimulates).
#pragma once

#include "brain/brain.h"
#include "brain/brain_spec.h"
#include "brain/electrodes.h"
#include "brain/modular_rnn.h"
#include "sim/task.h"

namespace copac::brain {

class MrnnBrain : public Brain {
 public:
  // Copies `rnn` (lesion it before or through rnn()); electrodes lie on its M1 units (the
  // layout's units must equal rnn.units_per_module()).
  MrnnBrain(const ModularRnn& rnn, std::vector<double> act_low, std::vector<double> act_high,
            ElectrodeLayout electrodes);
  MrnnBrain(const ModularRnn& rnn, std::vector<double> act_low, std::vector<double> act_high,
            ElectrodeSettings electrodes);

  int obs_dim() const override { return rnn_.obs_dim(); }
  int act_dim() const override { return rnn_.act_dim(); }
  int stim_dim() const override { return electrodes_.count(); }
  void Reset(uint64_t seed) override;
  void Act(const double* obs, const double* stim, double* action) override;

  // State: [x (units), r (units), the electrodes' buffer (units_per_module)]. The last current
  // (current()) is inspection only: the next step does not read it.
  int state_size() const override { return 2 * rnn_.units() + electrodes_.units(); }
  void SaveState(double* state) const override;
  void RestoreState(const double* state) override;
  // Rejects non-finite entries, rates outside [0, 1] and activity on silenced units.
  void CheckState(const double* state) const override;
  void ActFrom(const double* state, const double* obs, const double* stim, double* action) override;

  // What electrode k records: sum_i W(i, k) r_M1(i), the weighted M1 rates at its site (K values).
  int recorded_size() const override { return electrodes_.count(); }
  void RecordedActivity(double* out) const override;
  // kind "mrnn": electrode weights and gain/decay, the unit and connection masks, x, r, the
  // current, the electrode buffer and the recorded activity.
  BrainDescription Describe() const override;

  ModularRnn& rnn() { return rnn_; }
  const ModularRnn& rnn() const { return rnn_; }
  const Electrodes& electrodes() const { return electrodes_; }
  const Eigen::VectorXf& state() const { return x_; }    // x, all units
  const Eigen::VectorXf& rates() const { return r_; }    // r = max(0, tanh x)
  const Eigen::VectorXf& current() const { return s_; }  // the last stimulation current into M1

 private:
  void ActOn(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r, Eigen::Ref<Eigen::VectorXf> buffer,
             Eigen::Ref<Eigen::VectorXf> current, const double* obs, const double* stim, double* action);

  ModularRnn rnn_;
  Electrodes electrodes_;
  Eigen::VectorXf x_, r_, s_;
  std::vector<double> unit_action_;
  // ActFrom's copies of a state
  Eigen::VectorXf x_from_, r_from_, buffer_from_, s_from_;
};

// The task's healthy modular RNN mrnn/<task_id>.rnn under spec.network_roots with a fraction
// spec.lesion of its M1 units silenced (spec.injury_seed): the one place the modular RNN is
// lesioned. Validates spec first. (Python reads its unit mask to place electrodes after the injury.)
ModularRnn InjuredModularRnn(const BrainSpec& spec);

// The registry's "mrnn" (brain/brain_registry.h): InjuredModularRnn(spec), stimulated through
// spec.electrode_layout, else the preset spec.electrode_preset with stim_dim electrodes.
std::unique_ptr<Brain> MakeMrnnBrain(const BrainSpec& spec, const sim::TaskSpec& task);

}  // namespace copac::brain
