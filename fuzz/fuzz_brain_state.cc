// MrnnBrain::CheckState / RestoreState on an untrusted brain state (the packaged myoElbow modular
// RNN with the "icml" electrodes). Input: state_size doubles, then an observation and a
// stimulation. An accepted state must act within the action box, and ActFrom(state) must equal
// Act after RestoreState(state).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "brain/modular_rnn.h"
#include "brain/mrnn_brain.h"
#include "fuzz_check.h"

namespace {
copac::brain::MrnnBrain& Brain() {
  static copac::brain::MrnnBrain brain = [] {
    const copac::brain::ModularRnn rnn =
        copac::brain::ModularRnn::Load(std::string(COPAC_MODELS_DIR) + "/mrnn/myoElbowPose1D6MRandom-v0.rnn");
    return copac::brain::MrnnBrain(rnn, std::vector<double>(rnn.act_dim(), 0.0),
                                   std::vector<double>(rnn.act_dim(), 1.0), copac::brain::ElectrodePreset("icml", 2));
  }();
  return brain;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  copac::brain::MrnnBrain& brain = Brain();
  const int n = brain.state_size(), obs_dim = brain.obs_dim(), stim_dim = brain.stim_dim();
  // missing bytes read as zeros, so that short inputs still reach the checks
  std::vector<double> values(n + obs_dim + stim_dim, 0.0);
  std::memcpy(values.data(), data, std::min(size, values.size() * sizeof(double)));
  const double* state = values.data();
  std::vector<double> obs(values.begin() + n, values.begin() + n + obs_dim);
  std::vector<double> stim(values.begin() + n + obs_dim, values.end());
  // the brain's callers pass finite observations and enveloped stimulation only
  for (double& o : obs) o = std::isfinite(o) ? std::clamp(o, -1e6, 1e6) : 0.0;
  for (double& c : stim) c = std::isfinite(c) ? std::clamp(c, -5.0, 5.0) : 0.0;

  brain.Reset(0);
  std::vector<double> before(n);
  brain.SaveState(before.data());
  bool accepted = true;
  try {
    brain.RestoreState(state);
  } catch (const std::invalid_argument& e) {
    copac::fuzz::CheckRefusal(e, "brain state");
    accepted = false;
  }
  std::vector<double> after(n);
  brain.SaveState(after.data());
  if (!accepted) {
    COPAC_FUZZ_REQUIRE(std::memcmp(before.data(), after.data(), n * sizeof(double)) == 0,
                       "a refused brain state changed the brain");
    return 0;
  }
  std::vector<double> from(brain.act_dim()), acted(brain.act_dim());
  brain.ActFrom(state, obs.data(), stim.data(), from.data());
  brain.Act(obs.data(), stim.data(), acted.data());
  for (int k = 0; k < brain.act_dim(); ++k) {
    COPAC_FUZZ_REQUIRE(acted[k] >= 0.0 && acted[k] <= 1.0, "an action outside the box: " + std::to_string(acted[k]));
    COPAC_FUZZ_REQUIRE(std::memcmp(&from[k], &acted[k], sizeof(double)) == 0,
                       "ActFrom(state) differs from Act after RestoreState(state)");
  }
  return 0;
}
