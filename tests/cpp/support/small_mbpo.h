// MBPO at the sizes of the tests that check bookkeeping, checkpoints and the envelope rather than
// learning: 32-wide networks, 4 model members, fits every 50 real steps, 16 rollouts and 2 updates
// per step. A test changes the one field it is about.
#pragma once

#include <cstdint>

#include "copac/mbpo_stimulation_policy.h"

namespace copac::test {

inline MbpoSettings SmallMbpoSettings(uint64_t seed) {
  MbpoSettings s;
  s.model.hidden = {32, 32};
  s.model.members = 4;
  s.model.elites = 2;
  s.model.batch_size = 64;
  s.model.max_epochs = 20;
  s.sac.hidden = {32, 32};
  s.sac.batch_size = 32;
  s.sac.buffer_size = 5000;
  s.model_train_period = 50;
  s.rollouts_per_step = 16;
  s.updates_per_step = 2;
  s.real_buffer_size = 2000;
  s.seed = seed;
  return s;
}

}  // namespace copac::test
