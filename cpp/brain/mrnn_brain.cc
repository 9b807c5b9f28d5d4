#include "brain/mrnn_brain.h"

#include <stdexcept>
#include <string>

namespace copac::brain {

MrnnBrain::MrnnBrain(const ModularRnn& rnn, std::vector<double> low, std::vector<double> high,
                     ElectrodeSettings electrodes)
    : Brain(std::move(low), std::move(high)),
      rnn_(rnn),
      electrodes_(rnn.units_per_module(), electrodes),
      x_(rnn.units()),
      r_(rnn.units()),
      s_(Eigen::VectorXf::Zero(rnn.units_per_module())),
      unit_action_(rnn.act_dim()) {
  if (static_cast<int>(act_low().size()) != rnn.act_dim() || act_high().size() != act_low().size()) {
    throw std::invalid_argument("MrnnBrain: action bounds have " + std::to_string(act_low().size()) +
                                " entries, the network acts in " + std::to_string(rnn.act_dim()));
  }
  Reset(0);
}

void MrnnBrain::Reset(uint64_t) {
  rnn_.ResetState(x_, r_);
  electrodes_.Reset();
  s_.setZero();
}

void MrnnBrain::Act(const double* obs, const double* stim, double* action) {
  electrodes_.Step(stim, s_);
  rnn_.Step(x_, r_, obs, s_, unit_action_.data());
  for (int j = 0; j < act_dim(); ++j) action[j] = Rescale(j, unit_action_[j]);
}

}  // namespace copac::brain
