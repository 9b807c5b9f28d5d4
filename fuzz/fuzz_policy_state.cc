// StimulationPolicy::LoadState through ReadPolicyState (a COPACPOL file's payload: obs_dim,
// stim_dim, then the policy's state, which starts with WriteStateHead's kind and amplitude) for
// the four checkpointable learners in fuzz/policy_setups.h's small configurations. The first byte
// picks the learner: CopAC agent, SAC, MBPO, inverse model. An accepted state must
//   save back to bytes that a fresh policy accepts and saves identically (what LoadState keeps is
//     exactly what SaveState writes, the checkpoints' promise);
//   then act the same in the original and the copy, exploring and evaluating, bit for bit, and
//     inside the box [-amplitude, amplitude] wherever the stimulation is finite (finite but
//     absurd weights may overflow to NaN; the envelope zeroes that, it is not a file question);
//   then observe one real transition and end the episode: the counters and buffers it restored
//     must keep working (an update may stop on the learners' own non-finite guard).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "copac/policy_checkpoint.h"
#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "policy_setups.h"

namespace {

// how the loaders name the input in their refusals
constexpr char kContext[] = "policy state file 'fuzz.pol'";

std::string Saved(const copac::StimulationPolicy& policy) {
  copac::nn::BinaryWriter out;
  copac::WritePolicyState(policy, out);
  return out.bytes();
}

bool NonFiniteGuard(const std::exception& e) {
  const std::string what = e.what();
  return what.find("non-finite") != std::string::npos || what.find("not finite") != std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % copac::fuzz::kPolicyKinds;
  std::unique_ptr<copac::StimulationPolicy> policy = copac::fuzz::MakePolicy(kind);
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), kContext);
  if (!copac::fuzz::LoadOrRefuse([&] { copac::ReadPolicyState(*policy, in); }, "fuzz.pol")) return 0;

  const std::string saved = Saved(*policy);
  std::unique_ptr<copac::StimulationPolicy> copy = copac::fuzz::MakePolicy(kind);
  copac::fuzz::RequireResavedStateLoads(
      saved, kContext, [&](copac::nn::BinaryReader& again) { copac::ReadPolicyState(*copy, again); },
      [&] { return Saved(*copy); });

  const int obs_dim = policy->obs_dim(), stim_dim = policy->stim_dim();
  const double amplitude = copac::safety::EnvelopeSettings{}.amplitude;
  std::vector<double> obs(obs_dim, 0.3), next_obs(obs_dim, 0.25), a(stim_dim), b(stim_dim);
  obs[0] = 0.9;  // a point on Pendulum's (cos, sin, velocity) observation
  for (bool training : {true, false}) {
    policy->Act(obs.data(), training, a.data());
    copy->Act(obs.data(), training, b.data());
    COPAC_FUZZ_REQUIRE(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0,
                       "the original and the restored copy act differently");
    for (double c : a) {
      COPAC_FUZZ_REQUIRE(!(std::abs(c) > amplitude), "a stimulation outside the box: " + std::to_string(c));
    }
  }

  const std::vector<double> applied = {1.0, -0.5}, world_action = {0.5};
  copac::Transition step;
  step.obs = obs.data();
  step.applied_stim = applied.data();
  step.world_action = world_action.data();
  step.reward = -1.0;
  step.next_obs = next_obs.data();
  step.truncated = true;
  try {
    policy->Observe(step);
    policy->EndEpisode();
  } catch (const std::runtime_error& e) {
    COPAC_FUZZ_REQUIRE(NonFiniteGuard(e), std::string("a restored policy failed to learn: ") + e.what());
  }
  return 0;
}
