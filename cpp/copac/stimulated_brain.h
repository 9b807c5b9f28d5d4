// A brain behind its safety envelope: the only way stimulation reaches a brain.
#pragma once

#include <memory>
#include <vector>

#include "brain/brain.h"
#include "safety/stim_envelope.h"

namespace copac {

class StimulatedBrain {
 public:
  StimulatedBrain(std::unique_ptr<brain::Brain> brain, safety::EnvelopeSettings envelope);

  // Starts an episode for the brain and the envelope.
  void Reset(uint64_t seed);
  // The envelope turns `stim` into the stimulation the brain receives (written to `applied`,
  // stim_dim entries), then the brain writes its world action (act_dim). No allocation.
  safety::EnvelopeReport Act(const double* obs, const double* stim, double* applied, double* action);
  // f for one step from a brain state (brain().state_size() doubles, see Brain::SaveState):
  // the envelope's Preview of `stim` (as it stands now, not advanced) goes to `applied`, then
  // the brain's ActFrom writes the action. Neither the brain nor the envelope changes. No
  // allocation.
  safety::EnvelopeReport ActFrom(const double* state, const double* obs, const double* stim, double* applied,
                                 double* action);

  brain::Brain& brain() { return *brain_; }
  const brain::Brain& brain() const { return *brain_; }
  const safety::StimEnvelope& envelope() const { return envelope_; }
  // for SaveState / RestoreState of the envelope's own state (previous stimulation, charge)
  safety::StimEnvelope& envelope() { return envelope_; }
  int stim_dim() const { return brain_->stim_dim(); }

 private:
  std::unique_ptr<brain::Brain> brain_;
  safety::StimEnvelope envelope_;
};

}  // namespace copac
