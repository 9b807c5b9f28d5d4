#include "safety/stim_envelope.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace copac::safety {

void EnvelopeSettings::Validate() const {
  const FieldCheck check("EnvelopeSettings");
  check.Require(std::isfinite(amplitude) && amplitude > 0, "amplitude", "positive and finite", amplitude);
  check.Require(std::isfinite(max_slew) && max_slew >= 0, "max_slew", ">= 0 (0 = no limit)", max_slew);
  check.Require(std::isfinite(charge_budget) && charge_budget >= 0, "charge_budget", ">= 0 (0 = no budget)",
                charge_budget);
}

StimEnvelope::StimEnvelope(int dim, EnvelopeSettings settings) : dim_(dim), settings_(settings) {
  if (dim <= 0) throw std::invalid_argument("StimEnvelope dim should be positive, got " + std::to_string(dim));
  settings_.Validate();
  previous_.assign(dim, 0.0);
}

void StimEnvelope::Reset() {
  std::fill(previous_.begin(), previous_.end(), 0.0);
  charge_used_ = 0.0;
}

EnvelopeReport StimEnvelope::Compute(const double* in, double* out, double* charge_spent) const {
  EnvelopeReport report;
  *charge_spent = 0.0;
  for (int k = 0; k < dim_; ++k) report.non_finite |= !std::isfinite(in[k]);
  if (report.non_finite) {
    // the whole vector is untrustworthy: stimulate nothing this step
    for (int k = 0; k < dim_; ++k) out[k] = 0.0;
    report.changed = true;
    return report;
  }
  const double amp = settings_.amplitude, slew = settings_.max_slew;
  for (int k = 0; k < dim_; ++k) {
    double c = std::clamp(in[k], -amp, amp);
    if (slew > 0) c = std::clamp(c, previous_[k] - slew, previous_[k] + slew);
    report.changed |= c != in[k];
    out[k] = c;
  }
  if (settings_.charge_budget > 0) {
    double charge = 0.0;
    for (int k = 0; k < dim_; ++k) charge += std::abs(out[k]);
    const double left = std::max(0.0, settings_.charge_budget - charge_used_);
    if (charge > left) {
      // scale down to what the budget has left (zero once it is spent, and zero if the sum
      // overflowed, which only an amplitude near the largest double allows)
      const double scale = charge > 0 && std::isfinite(charge) ? left / charge : 0.0;
      charge = 0.0;
      for (int k = 0; k < dim_; ++k) {
        out[k] *= scale;
        charge += std::abs(out[k]);
      }
      // what was delivered, never counted above what was left (the products round)
      charge = std::min(charge, left);
      report.changed = true;
    }
    *charge_spent = charge;
  }
  return report;
}

EnvelopeReport StimEnvelope::Apply(const double* in, double* out) {
  double charge = 0.0;
  const EnvelopeReport report = Compute(in, out, &charge);
  charge_used_ += charge;
  for (int k = 0; k < dim_; ++k) previous_[k] = out[k];
  if (report.changed) ++events_;
  if (report.non_finite) ++non_finite_events_;
  return report;
}

EnvelopeReport StimEnvelope::Preview(const double* in, double* out) const {
  double charge = 0.0;
  return Compute(in, out, &charge);
}

void StimEnvelope::SaveState(double* state) const {
  for (int k = 0; k < dim_; ++k) state[k] = previous_[k];
  state[dim_] = charge_used_;
}

void StimEnvelope::RestoreState(const double* state) {
  for (int k = 0; k < dim_; ++k) {
    if (!(std::abs(state[k]) <= settings_.amplitude)) {
      throw std::invalid_argument("envelope state: previous stimulation[" + std::to_string(k) +
                                  "] should be finite with |c| <= " + std::to_string(settings_.amplitude) + ", got " +
                                  std::to_string(state[k]));
    }
  }
  if (!(std::isfinite(state[dim_]) && state[dim_] >= 0)) {
    throw std::invalid_argument("envelope state: charge used should be finite and >= 0, got " +
                                std::to_string(state[dim_]));
  }
  for (int k = 0; k < dim_; ++k) previous_[k] = state[k];
  charge_used_ = state[dim_];
}

}  // namespace copac::safety
