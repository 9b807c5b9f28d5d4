#include "copac/stimulated_brain.h"

#include <stdexcept>

namespace copac {

StimulatedBrain::StimulatedBrain(std::unique_ptr<brain::Brain> brain, safety::EnvelopeSettings envelope)
    : brain_((brain ? void() : throw std::invalid_argument("StimulatedBrain needs a brain"), std::move(brain))),
      envelope_(brain_->stim_dim(), envelope) {}

void StimulatedBrain::Reset(uint64_t seed) {
  brain_->Reset(seed);
  envelope_.Reset();
}

safety::EnvelopeReport StimulatedBrain::Act(const double* obs, const double* stim, double* applied, double* action) {
  const safety::EnvelopeReport report = envelope_.Apply(stim, applied);
  brain_->Act(obs, applied, action);
  return report;
}

safety::EnvelopeReport StimulatedBrain::ActFrom(const double* state, const double* obs, const double* stim,
                                                double* applied, double* action) {
  const safety::EnvelopeReport report = envelope_.Preview(stim, applied);
  brain_->ActFrom(state, obs, applied, action);
  return report;
}

}  // namespace copac
