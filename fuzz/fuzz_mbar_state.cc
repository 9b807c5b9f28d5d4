// CoprocessorMdp::LoadState (M-bar: the task's saved state, the last observation, the brain's state,
// the envelope's state, the episode's envelope events) on the two M-bars of fuzz/policy_setups.h,
// picked by the first byte: Pendulum through the lesioned MLP brain (no brain state) or through a
// small modular RNN on 16 electrodes (a recurrent state that MrnnBrain::CheckState checks). Every
// input starts from the same M-bar after Reset(0). An accepted state must
//   save back to bytes that a fresh M-bar accepts and saves identically;
//   then step the original and the copy identically, bit for bit (observation, world action,
//     the stimulation the brain received, reward, envelope events), with every stimulation the
//     brain received inside the envelope's box, or refuse to step because its episode ended (or,
//     from an observation outside Pendulum's box, because the brain's action is not finite).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "policy_setups.h"

namespace {

// how the loaders name the input in their refusals
constexpr char kContext[] = "M-bar state 'fuzz.mbar'";

std::string Saved(const copac::CoprocessorMdp& mdp) {
  copac::nn::BinaryWriter out;
  mdp.SaveState(out);
  return out.bytes();
}

// Whether the observation the next step starts from is one the task can produce (Pendulum's box
// is exact: cos and sin in [-1, 1], the speed clipped to [-8, 8]).
bool InBox(const copac::sim::TaskSpec& spec, const copac::sim::Vec& obs) {
  for (Eigen::Index i = 0; i < obs.size(); ++i) {
    if (!(obs[i] >= spec.obs_low[i] && obs[i] <= spec.obs_high[i])) return false;
  }
  return true;
}

bool SameBits(const copac::sim::Vec& a, const copac::sim::Vec& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = data[0] % copac::fuzz::kMbarKinds;
  std::unique_ptr<copac::CoprocessorMdp> mdp = copac::fuzz::MakeMbar(kind);
  const int obs_dim = mdp->task().spec().obs_dim, act_dim = mdp->task().spec().act_dim, stim_dim = mdp->stim_dim();
  copac::sim::Vec obs_a(obs_dim), obs_b(obs_dim);
  mdp->Reset(0, obs_a);
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), kContext);
  if (!copac::fuzz::LoadOrRefuse([&] { mdp->LoadState(in); }, "fuzz.mbar")) return 0;

  const std::string saved = Saved(*mdp);
  std::unique_ptr<copac::CoprocessorMdp> copy = copac::fuzz::MakeMbar(kind);
  copy->Reset(0, obs_b);
  copac::fuzz::RequireResavedStateLoads(
      saved, kContext, [&](copac::nn::BinaryReader& again) { copy->LoadState(again); }, [&] { return Saved(*copy); });
  COPAC_FUZZ_REQUIRE(copy->envelope_events() == mdp->envelope_events(), "the envelope events differ in the copy");

  const bool loaded_in_box = InBox(mdp->task().spec(), mdp->observation());
  const double amplitude = copac::fuzz::MbarEnvelope().amplitude;
  copac::sim::Vec stim(stim_dim), act_a(act_dim), act_b(act_dim), applied_a(stim_dim), applied_b(stim_dim);
  for (int t = 0; t < 3; ++t) {
    if (!mdp->task().episode_active()) {
      // a state saved after its episode ended: stepping is a logic error until Reset
      COPAC_FUZZ_REQUIRE(!copy->task().episode_active(), "the copy's episode is open, the original's is not");
      try {
        mdp->Step(stim, obs_a, act_a, applied_a);
        copac::fuzz::Fail("an ended episode stepped");
      } catch (const std::logic_error&) {
      }
      return 0;
    }
    stim.setConstant(t % 2 ? 4.5 : -4.5);  // beyond the slew limit: the envelope acts
    copac::CoprocessorStep sa;
    try {
      sa = mdp->Step(stim, obs_a, act_a, applied_a);
    } catch (const std::invalid_argument& e) {
      // An observation finite in float but one Pendulum cannot produce (cos = 1e30) is accepted
      // (no observation box is a reliable bound for every task); the brain's float arithmetic may
      // overflow on it to a NaN world action, which the task's action check refuses by name. That
      // refusal is the guard, like fuzz_sac_checkpoint's non-finite guard: allowed only when the
      // loaded observation was outside Pendulum's exact box, and the copy must refuse the same.
      COPAC_FUZZ_REQUIRE(std::string(e.what()).find("is not finite") != std::string::npos && !loaded_in_box,
                         std::string("a step from an accepted state failed: ") + e.what());
      try {
        copy->Step(stim, obs_b, act_b, applied_b);
        copac::fuzz::Fail("the copy stepped where the original refused");
      } catch (const std::invalid_argument&) {
      }
      return 0;
    }
    const copac::CoprocessorStep sb = copy->Step(stim, obs_b, act_b, applied_b);
    COPAC_FUZZ_REQUIRE(SameBits(obs_a, obs_b) && SameBits(act_a, act_b) && SameBits(applied_a, applied_b),
                       "the original and the restored copy step differently");
    COPAC_FUZZ_REQUIRE(std::memcmp(&sa.result.reward, &sb.result.reward, sizeof(double)) == 0 &&
                           sa.result.terminated == sb.result.terminated && sa.result.truncated == sb.result.truncated,
                       "the original and the restored copy report different steps");
    COPAC_FUZZ_REQUIRE(mdp->envelope_events() == copy->envelope_events(), "the envelope events diverged");
    for (int k = 0; k < stim_dim; ++k) {
      COPAC_FUZZ_REQUIRE(std::isfinite(applied_a[k]) && std::abs(applied_a[k]) <= amplitude,
                         "the brain received a stimulation outside the envelope: " + std::to_string(applied_a[k]));
    }
  }
  return 0;
}
