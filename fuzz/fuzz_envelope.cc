// The stimulation safety envelope under random settings, stimulation sequences, resets and
// restored states. Whatever comes in, what comes out must be inside the envelope:
//   finite, |c_k| <= amplitude, all zero for a vector with a non-finite entry;
//   out = s * c for one s in [0, 1], where c is the input clamped to the box and to the slew
//   window around the previous output (the envelope only ever scales towards zero beyond that);
//   the episode's charge sum_t sum_k |c_k| never exceeds the budget;
//   Preview writes what Apply then writes, and reports match what was done.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_check.h"
#include "safety/stim_envelope.h"

namespace {

double Value(FuzzedDataProvider& fdp) {
  // mostly moderate values, sometimes the extremes
  switch (fdp.ConsumeIntegralInRange(0, 7)) {
    case 0: return fdp.ConsumeFloatingPoint<double>();  // any double, NaN and inf included
    case 1: return 0.0;
    default: return fdp.ConsumeFloatingPointInRange(-20.0, 20.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider fdp(data, size);
  const int dim = fdp.ConsumeIntegralInRange(1, 8);
  copac::safety::EnvelopeSettings settings;
  settings.amplitude = fdp.ConsumeBool() ? Value(fdp) : fdp.ConsumeFloatingPointInRange(0.01, 10.0);
  settings.max_slew =
      fdp.ConsumeBool() ? Value(fdp) : (fdp.ConsumeBool() ? 0.0 : fdp.ConsumeFloatingPointInRange(0.0, 3.0));
  settings.charge_budget =
      fdp.ConsumeBool() ? Value(fdp) : (fdp.ConsumeBool() ? 0.0 : fdp.ConsumeFloatingPointInRange(0.0, 50.0));
  const bool valid = std::isfinite(settings.amplitude) && settings.amplitude > 0 && std::isfinite(settings.max_slew) &&
                     settings.max_slew >= 0 && std::isfinite(settings.charge_budget) && settings.charge_budget >= 0;
  std::unique_ptr<copac::safety::StimEnvelope> made;
  try {
    made = std::make_unique<copac::safety::StimEnvelope>(dim, settings);
  } catch (const std::invalid_argument& e) {
    COPAC_FUZZ_REQUIRE(!valid, std::string("valid settings refused: ") + e.what());
    copac::fuzz::CheckRefusal(e, "EnvelopeSettings.");
    return 0;
  }
  COPAC_FUZZ_REQUIRE(valid, "invalid settings accepted");
  copac::safety::StimEnvelope& envelope = *made;
  const double amp = settings.amplitude, slew = settings.max_slew, budget = settings.charge_budget;

  std::vector<double> prev(dim, 0.0), in(dim), out(dim), preview(dim), clamped(dim), state(dim + 1);
  double used = 0.0;  // this episode's charge, as the envelope should count it
  const double tol = 1e-9;
  while (fdp.remaining_bytes() > 0) {
    const int op = fdp.ConsumeIntegralInRange(0, 15);
    if (op == 0) {
      envelope.Reset();
      std::fill(prev.begin(), prev.end(), 0.0);
      used = 0.0;
      continue;
    }
    if (op == 1) {
      for (double& v : state) v = Value(fdp);
      try {
        envelope.RestoreState(state.data());
        for (int k = 0; k < dim; ++k) prev[k] = state[k];
        used = state[dim];
      } catch (const std::invalid_argument& e) {
        copac::fuzz::CheckRefusal(e, "envelope state");
      }
      envelope.SaveState(state.data());
      for (int k = 0; k < dim; ++k)
        COPAC_FUZZ_REQUIRE(state[k] == prev[k], "the envelope's previous stimulation is not what it was given");
      COPAC_FUZZ_REQUIRE(state[dim] == used, "the envelope's charge is not what it was given");
      continue;
    }
    for (double& v : in) v = Value(fdp);
    const copac::safety::EnvelopeReport previewed = envelope.Preview(in.data(), preview.data());
    const copac::safety::EnvelopeReport report = envelope.Apply(in.data(), out.data());
    COPAC_FUZZ_REQUIRE(std::memcmp(preview.data(), out.data(), dim * sizeof(double)) == 0,
                       "Preview differs from Apply");
    COPAC_FUZZ_REQUIRE(previewed.changed == report.changed && previewed.non_finite == report.non_finite,
                       "Preview's report differs from Apply's");
    bool any_non_finite = false, differs = false;
    for (int k = 0; k < dim; ++k) {
      any_non_finite |= !std::isfinite(in[k]);
      differs |= out[k] != in[k];
      COPAC_FUZZ_REQUIRE(std::isfinite(out[k]) && std::abs(out[k]) <= amp,
                         "stimulation outside the amplitude box: " + std::to_string(out[k]));
    }
    COPAC_FUZZ_REQUIRE(report.non_finite == any_non_finite, "non_finite report wrong");
    COPAC_FUZZ_REQUIRE(!differs || report.changed, "a changed stimulation reported as unchanged");
    // the one over-report allowed: a budget scale so close to 1 that the outputs round to the inputs
    COPAC_FUZZ_REQUIRE(differs || !report.changed || budget > 0, "an unchanged stimulation reported as changed");
    if (any_non_finite) {
      for (int k = 0; k < dim; ++k) COPAC_FUZZ_REQUIRE(out[k] == 0.0, "a non-finite input let stimulation through");
    } else {
      // out = s * clamped, with one s in [0, 1] (s = 1 unless the budget scaled it)
      double s_low = 0.0, s_high = 1.0;
      for (int k = 0; k < dim; ++k) {
        double c = std::clamp(in[k], -amp, amp);
        if (slew > 0) c = std::clamp(c, prev[k] - slew, prev[k] + slew);
        clamped[k] = c;
        if (c == 0.0) {
          COPAC_FUZZ_REQUIRE(out[k] == 0.0, "stimulation where the clamped input is zero");
          continue;
        }
        const double s = out[k] / c;
        COPAC_FUZZ_REQUIRE(s >= -tol && s <= 1.0 + tol,
                           "stimulation beyond the slew window or the box: " + std::to_string(out[k]) +
                               " for clamped " + std::to_string(c));
        s_low = std::max(s_low, s);
        s_high = std::min(s_high, s);
      }
      COPAC_FUZZ_REQUIRE(s_low <= s_high + 1e-7 || budget == 0.0, "channels scaled by different factors");
      if (budget == 0.0) {
        for (int k = 0; k < dim; ++k)
          COPAC_FUZZ_REQUIRE(out[k] == clamped[k], "changed beyond the box and slew without a budget");
      }
    }
    double charge = 0.0;
    for (int k = 0; k < dim; ++k) charge += std::abs(out[k]);
    if (budget > 0) {
      const double left = std::max(0.0, budget - used);
      COPAC_FUZZ_REQUIRE(charge <= left + 1e-12 * std::max(left, 1.0),
                         "the episode's charge exceeded the budget: " + std::to_string(charge) + " spent, " +
                             std::to_string(left) + " left");
      used += charge;
      COPAC_FUZZ_REQUIRE(std::abs(envelope.charge_used() - used) <= 1e-9 * std::max(1.0, used),
                         "the envelope's charge count drifted");
      used = envelope.charge_used();  // the two sums round differently when the budget scales
    }
    prev = out;
  }
  return 0;
}
