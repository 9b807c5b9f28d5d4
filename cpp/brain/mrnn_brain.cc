#include "brain/mrnn_brain.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace copac::brain {

MrnnBrain::MrnnBrain(const ModularRnn& rnn, std::vector<double> low, std::vector<double> high,
                     ElectrodeLayout electrodes)
    : Brain(std::move(low), std::move(high)),
      rnn_(rnn),
      electrodes_(std::move(electrodes)),
      x_(rnn.units()),
      r_(rnn.units()),
      s_(Eigen::VectorXf::Zero(rnn.units_per_module())),
      unit_action_(rnn.act_dim()),
      x_from_(rnn.units()),
      r_from_(rnn.units()),
      buffer_from_(rnn.units_per_module()),
      s_from_(rnn.units_per_module()) {
  if (static_cast<int>(act_low().size()) != rnn.act_dim() || act_high().size() != act_low().size()) {
    throw std::invalid_argument("MrnnBrain: action bounds have " + std::to_string(act_low().size()) +
                                " entries, the network acts in " + std::to_string(rnn.act_dim()));
  }
  if (electrodes_.units() != rnn.units_per_module()) {
    throw std::invalid_argument("MrnnBrain: the electrode layout covers " + std::to_string(electrodes_.units()) +
                                " units, M1 has " + std::to_string(rnn.units_per_module()));
  }
  Reset(0);
}

MrnnBrain::MrnnBrain(const ModularRnn& rnn, std::vector<double> low, std::vector<double> high,
                     ElectrodeSettings electrodes)
    : MrnnBrain(rnn, std::move(low), std::move(high), EvenLayout(rnn.units_per_module(), electrodes)) {}

void MrnnBrain::Reset(uint64_t) {
  rnn_.ResetState(x_, r_);
  electrodes_.Reset();
  s_.setZero();
}

void MrnnBrain::ActOn(Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> r, Eigen::Ref<Eigen::VectorXf> buffer,
                      Eigen::Ref<Eigen::VectorXf> current, const double* obs, const double* stim, double* action) {
  electrodes_.StepOn(stim, buffer, current);
  rnn_.Step(x, r, obs, current, unit_action_.data());
  for (int j = 0; j < act_dim(); ++j) action[j] = Rescale(j, unit_action_[j]);
}

void MrnnBrain::Act(const double* obs, const double* stim, double* action) {
  ActOn(x_, r_, electrodes_.mutable_buffer(), s_, obs, stim, action);
}

void MrnnBrain::SaveState(double* state) const {
  const int units = rnn_.units(), n = electrodes_.units();
  for (int i = 0; i < units; ++i) state[i] = x_[i];
  for (int i = 0; i < units; ++i) state[units + i] = r_[i];
  for (int i = 0; i < n; ++i) state[2 * units + i] = electrodes_.buffer()[i];
}

void MrnnBrain::CheckState(const double* state) const {
  const int units = rnn_.units(), n = electrodes_.units();
  const Eigen::VectorXf& mask = rnn_.unit_mask();
  auto reject = [](const char* part, int i, double value, const char* expected) {
    throw std::invalid_argument(std::string("brain state: ") + part + "[" + std::to_string(i) + "] should be " +
                                expected + ", got " + std::to_string(value));
  };
  for (int i = 0; i < units; ++i) {
    const double x = state[i], r = state[units + i];
    // the brain runs in float: a finite double past float's range would become inf there
    if (!(std::abs(x) <= std::numeric_limits<float>::max())) reject("x", i, x, "finite in float");
    if (!(r >= 0.0 && r <= 1.0)) reject("r", i, r, "in [0, 1] (a rectified tanh rate)");
    if (mask[i] == 0.0f && (x != 0.0 || r != 0.0)) {
      reject(x != 0.0 ? "x" : "r", i, x != 0.0 ? x : r, "0 (the unit is silenced)");
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!(std::abs(state[2 * units + i]) <= std::numeric_limits<float>::max())) {
      reject("electrode buffer", i, state[2 * units + i], "finite in float");
    }
  }
}

void MrnnBrain::RestoreState(const double* state) {
  CheckState(state);  // before anything is written: a rejected state leaves the brain as it was
  const int units = rnn_.units(), n = electrodes_.units();
  for (int i = 0; i < units; ++i) x_[i] = static_cast<float>(state[i]);
  for (int i = 0; i < units; ++i) r_[i] = static_cast<float>(state[units + i]);
  Eigen::VectorXf& buffer = electrodes_.mutable_buffer();
  for (int i = 0; i < n; ++i) buffer[i] = static_cast<float>(state[2 * units + i]);
}

void MrnnBrain::ActFrom(const double* state, const double* obs, const double* stim, double* action) {
  const int units = rnn_.units(), n = electrodes_.units();
  for (int i = 0; i < units; ++i) x_from_[i] = static_cast<float>(state[i]);
  for (int i = 0; i < units; ++i) r_from_[i] = static_cast<float>(state[units + i]);
  for (int i = 0; i < n; ++i) buffer_from_[i] = static_cast<float>(state[2 * units + i]);
  ActOn(x_from_, r_from_, buffer_from_, s_from_, obs, stim, action);
}

BrainDescription MrnnBrain::Describe() const {
  BrainDescription d;
  d.kind = "mrnn";
  d.state_layout = "x: " + std::to_string(rnn_.units()) + ", r: " + std::to_string(rnn_.units()) +
                   ", electrode buffer: " + std::to_string(electrodes_.units());
  Eigen::VectorXd recorded(recorded_size());
  RecordedActivity(recorded.data());
  d.parts = {{"electrode_weights", electrodes_.weights()},
             {"unit_mask", Eigen::VectorXf(rnn_.unit_mask())},
             {"connection_mask", nn::Matrix(rnn_.connection_mask())},
             {"state", x_},
             {"rates", r_},
             {"current", s_},
             {"electrode_buffer", Eigen::VectorXf(electrodes_.buffer())},
             {"electrode_gain", electrodes_.layout().gain},
             {"electrode_decay", electrodes_.layout().decay},
             {"recorded_activity", recorded}};
  return d;
}

void MrnnBrain::RecordedActivity(double* out) const {
  const nn::Matrix& w = electrodes_.weights();
  for (int k = 0; k < electrodes_.count(); ++k) {
    double sum = 0.0;
    for (int i = 0; i < electrodes_.units(); ++i) sum += static_cast<double>(w(i, k)) * r_[i];
    out[k] = sum;
  }
}

ModularRnn InjuredModularRnn(const BrainSpec& spec) {
  spec.Validate();
  // the modular RNNs are trained for the MyoSuite tasks alone, so another task has no file
  ModularRnn rnn = ModularRnn::Load(FindNetwork(spec, "mrnn/" + spec.task_id + ".rnn",
                                                "the modular RNN brain is for the MyoSuite tasks; train one with "
                                                "python -m copac_cpp.experiments.train_mrnn"));
  rnn.SilenceFraction(Module::kM1, spec.lesion, spec.injury_seed);
  return rnn;
}

std::unique_ptr<Brain> MakeMrnnBrain(const BrainSpec& spec, const sim::TaskSpec& task) {
  const ModularRnn rnn = InjuredModularRnn(spec);
  // a preset is laid on this network's M1 line, bit for bit the electrodes of docs/spec.md §3.2
  ElectrodeLayout layout =
      spec.electrode_layout ? *spec.electrode_layout
                            : EvenLayout(rnn.units_per_module(), ElectrodePreset(spec.electrode_preset, spec.stim_dim));
  return std::make_unique<MrnnBrain>(rnn, task.act_low, task.act_high, std::move(layout));
}

}  // namespace copac::brain
