// The stimulation safety envelope (docs/spec.md §11): every stimulation passes it before any brain
// sees it. Hard amplitude box, optional per-step slew limit, optional per-episode charge
// budget, and zero stimulation in place of any vector with a non-finite entry. The slew limit
// bounds what the policy asks for; the envelope's own moves towards zero (the non-finite
// fallback, scaling down as the budget runs out) may be faster.
#pragma once

#include <cstdint>
#include <vector>

namespace copac::safety {

struct EnvelopeSettings {
  double amplitude = 5.0;      // |c_k| <= amplitude for every channel
  double max_slew = 0.0;       // |c_k(t) - c_k(t-1)| <= max_slew per step; 0 = no limit
  double charge_budget = 0.0;  // sum over the episode of sum_k |c_k| <= budget; 0 = no budget
  void Validate() const;       // throws std::invalid_argument naming the field
};

// What the envelope did to one stimulation.
struct EnvelopeReport {
  bool changed = false;     // the output differs from the input
  bool non_finite = false;  // the input had NaN or inf, and became zero
};

class StimEnvelope {
 public:
  StimEnvelope(int dim, EnvelopeSettings settings);

  // Starts an episode: the previous stimulation is zero and the whole charge budget is left.
  void Reset();
  // Writes the safe version of `in` (dim entries) to `out` (may alias `in`). No allocation.
  EnvelopeReport Apply(const double* in, double* out);
  // What Apply(in, out) would write now, without advancing the envelope (its previous
  // stimulation, charge used and counters stay as they are). No allocation.
  EnvelopeReport Preview(const double* in, double* out) const;

  // The state Apply depends on: [previous stimulation (dim), charge used this episode].
  int state_size() const { return dim_ + 1; }
  void SaveState(double* state) const;
  // Throws std::invalid_argument (leaving the envelope as it was) for a non-finite entry, a
  // previous stimulation outside the amplitude box or a negative charge.
  void RestoreState(const double* state);

  int dim() const { return dim_; }
  const EnvelopeSettings& settings() const { return settings_; }
  // Counts since construction.
  uint64_t events() const { return events_; }
  uint64_t non_finite_events() const { return non_finite_events_; }
  double charge_used() const { return charge_used_; }

 private:
  // out = the safe stimulation; *charge = the charge it spends. Changes nothing.
  EnvelopeReport Compute(const double* in, double* out, double* charge) const;

  int dim_;
  EnvelopeSettings settings_;
  std::vector<double> previous_;
  double charge_used_ = 0.0;
  uint64_t events_ = 0;
  uint64_t non_finite_events_ = 0;
};

}  // namespace copac::safety
