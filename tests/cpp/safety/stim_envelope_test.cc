#include "safety/stim_envelope.h"

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace copac::safety {
namespace {

TEST(StimEnvelope, ClampsToTheBoxAndCounts) {
  StimEnvelope env(2, EnvelopeSettings{});
  double in[2] = {7.0, -1.0}, out[2];
  EnvelopeReport r = env.Apply(in, out);
  EXPECT_EQ(out[0], 5.0);
  EXPECT_EQ(out[1], -1.0);
  EXPECT_TRUE(r.changed);
  double ok[2] = {1.0, 2.0};
  EXPECT_FALSE(env.Apply(ok, out).changed);
  EXPECT_EQ(env.events(), 1u);
}

TEST(StimEnvelope, NonFiniteBecomesZeroStimulation) {
  StimEnvelope env(3, EnvelopeSettings{});
  double in[3] = {1.0, std::nan(""), 2.0}, out[3];
  const EnvelopeReport r = env.Apply(in, out);
  EXPECT_TRUE(r.non_finite);
  for (double v : out) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(env.non_finite_events(), 1u);
}

TEST(StimEnvelope, SlewLimitAndChargeBudget) {
  StimEnvelope slew(1, EnvelopeSettings{5.0, 1.0, 0.0});
  double c = 4.0, out;
  slew.Apply(&c, &out);
  EXPECT_EQ(out, 1.0);
  slew.Apply(&c, &out);
  EXPECT_EQ(out, 2.0);
  slew.Reset();
  slew.Apply(&c, &out);
  EXPECT_EQ(out, 1.0);

  StimEnvelope budget(2, EnvelopeSettings{5.0, 0.0, 10.0});
  double pulse[2] = {3.0, -3.0}, o[2];
  budget.Apply(pulse, o);  // 6 used
  budget.Apply(pulse, o);  // 4 left: scaled to 2, -2
  EXPECT_DOUBLE_EQ(o[0], 2.0);
  EXPECT_DOUBLE_EQ(o[1], -2.0);
  budget.Apply(pulse, o);  // spent
  EXPECT_EQ(o[0], 0.0);
  EXPECT_DOUBLE_EQ(budget.charge_used(), 10.0);
}

TEST(StimEnvelope, RejectsBadSettings) {
  EXPECT_THROW(StimEnvelope(0, EnvelopeSettings{}), std::invalid_argument);
  EXPECT_THROW(StimEnvelope(2, EnvelopeSettings{-1.0}), std::invalid_argument);
  EXPECT_THROW(StimEnvelope(2, EnvelopeSettings{5.0, std::nan("")}), std::invalid_argument);
}

// Property: whatever comes in (random, huge, NaN, inf), what goes out is finite, inside the
// box and within the episode's charge budget, and it moves from the previous output by at
// most the slew limit, except towards zero (the envelope's own fallbacks: zero for a
// non-finite input, scaling down when the charge budget runs out).
TEST(StimEnvelope, FuzzedInputsNeverLeaveTheEnvelope) {
  const int dim = 4;
  StimEnvelope env(dim, EnvelopeSettings{5.0, 1.5, 400.0});
  std::mt19937_64 rng(123);
  std::uniform_int_distribution<int> kind(0, 5);
  std::uniform_real_distribution<double> small(-10, 10), exponent(-300, 300);
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),      std::numeric_limits<double>::denorm_min()};
  double in[dim], out[dim], prev[dim] = {0, 0, 0, 0};
  double episode_charge = 0.0;
  for (int step = 0; step < 200000; ++step) {
    if (step % 100 == 0) {
      env.Reset();
      std::fill(prev, prev + dim, 0.0);
      episode_charge = 0.0;
    }
    for (int k = 0; k < dim; ++k) {
      switch (kind(rng)) {
        case 0: in[k] = specials[rng() % 6]; break;
        case 1: in[k] = std::copysign(std::pow(10.0, exponent(rng) / 10.0), small(rng)); break;
        default: in[k] = small(rng);
      }
    }
    const EnvelopeReport report = env.Apply(in, out);
    double charge = 0.0;
    for (int k = 0; k < dim; ++k) {
      ASSERT_TRUE(std::isfinite(out[k])) << "step " << step;
      ASSERT_LE(std::abs(out[k]), 5.0) << "step " << step;
      if (report.non_finite) ASSERT_EQ(out[k], 0.0);
      const bool towards_zero = std::abs(out[k]) <= std::abs(prev[k]) && out[k] * prev[k] >= 0;
      ASSERT_TRUE(std::abs(out[k] - prev[k]) <= 1.5 + 1e-12 || towards_zero) << "step " << step;
      charge += std::abs(out[k]);
      prev[k] = out[k];
    }
    episode_charge += charge;
    ASSERT_LE(episode_charge, 400.0 + 1e-9) << "step " << step;
  }
}

// Preview answers what Apply would do now and leaves the envelope where it was; SaveState and
// RestoreState carry everything Apply depends on (slew and charge), so a restored envelope
// continues exactly like the original.
TEST(StimEnvelope, PreviewAndStateRoundTrip) {
  StimEnvelope env(2, EnvelopeSettings{5.0, 1.0, 30.0});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-8, 8);
  double in[2], out[2], seen[2];
  for (int t = 0; t < 5; ++t) {
    in[0] = u(rng);
    in[1] = u(rng);
    env.Apply(in, out);
  }
  std::vector<double> state(env.state_size());
  env.SaveState(state.data());
  EXPECT_EQ(state[2], env.charge_used());
  std::vector<std::array<double, 2>> ins, outs;
  for (int t = 0; t < 40; ++t) {  // long enough to spend the budget
    in[0] = u(rng);
    in[1] = u(rng);
    const uint64_t before = env.events();
    const double charge_before = env.charge_used();
    env.Preview(in, seen);
    EXPECT_EQ(env.events(), before);  // Preview counts nothing and spends nothing
    EXPECT_EQ(env.charge_used(), charge_before);
    env.Apply(in, out);
    EXPECT_EQ(seen[0], out[0]);
    EXPECT_EQ(seen[1], out[1]);
    ins.push_back({in[0], in[1]});
    outs.push_back({out[0], out[1]});
  }
  EXPECT_NEAR(env.charge_used(), 30.0, 1e-9);
  StimEnvelope copy(2, EnvelopeSettings{5.0, 1.0, 30.0});
  copy.RestoreState(state.data());
  for (size_t t = 0; t < ins.size(); ++t) {
    copy.Apply(ins[t].data(), out);
    EXPECT_EQ(out[0], outs[t][0]) << t;
    EXPECT_EQ(out[1], outs[t][1]) << t;
  }
  std::vector<double> bad = state;
  bad[0] = 6.0;  // outside the amplitude box
  EXPECT_THROW(copy.RestoreState(bad.data()), std::invalid_argument);
  bad = state;
  bad[2] = -1.0;
  EXPECT_THROW(copy.RestoreState(bad.data()), std::invalid_argument);
  bad[2] = std::nan("");
  EXPECT_THROW(copy.RestoreState(bad.data()), std::invalid_argument);
}

// Found by fuzz/fuzz_envelope: with an amplitude near the largest double the charge of one
// vector overflows to inf; the budget then zeroes the stimulation and counts nothing spent
// (before the fix it counted the whole remaining budget as spent on an all-zero output).
TEST(StimEnvelope, ChargeThatOverflowsZeroesTheStimulationAndCountsWhatWasDelivered) {
  StimEnvelope env(2, EnvelopeSettings{1e308, 0.0, 10.0});
  const double in[2] = {1e308, 1e308};
  double out[2];
  env.Apply(in, out);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(env.charge_used(), 0.0);
  const double small[2] = {3.0, -4.0};
  env.Apply(small, out);  // the whole budget is still there
  EXPECT_EQ(out[0], 3.0);
  EXPECT_EQ(out[1], -4.0);
  EXPECT_EQ(env.charge_used(), 7.0);
  const double more[2] = {4.0, 4.0};  // 8 asked, 3 left: scaled by 3/8
  env.Apply(more, out);
  EXPECT_DOUBLE_EQ(out[0], 1.5);
  EXPECT_LE(env.charge_used(), 10.0);
  EXPECT_NEAR(env.charge_used(), 10.0, 1e-12);
}

}  // namespace
}  // namespace copac::safety
