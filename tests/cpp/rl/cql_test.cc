#include "rl/cql.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "rl/sac.h"
#include "support/alloc_counter.h"

namespace copac::rl {
namespace {

// A narrow dataset: s ~ U[-1, 1]^2, the behaviour action a = 0.5 s_0 + N(0, 0.05^2) (one narrow band
// of actions per state), reward 1 - 4 (a - 0.5 s_0)^2, a fresh random next state, never terminal.
struct Narrow {
  Matrix obs, action, next_obs;
  Vector reward;
  std::vector<bool> terminated;
};

Narrow MakeNarrow(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  Narrow d;
  d.obs.resize(n, 2);
  d.next_obs.resize(n, 2);
  d.action.resize(n, 1);
  d.reward.resize(n);
  for (int i = 0; i < n; ++i) {
    d.obs.row(i) << u(rng), u(rng);
    d.next_obs.row(i) << u(rng), u(rng);
    d.action(i, 0) = std::fmax(-1.0f, std::fmin(1.0f, 0.5f * d.obs(i, 0) + noise(rng)));
    const float miss = d.action(i, 0) - 0.5f * d.obs(i, 0);
    d.reward[i] = 1.0f - 4.0f * miss * miss;
  }
  d.terminated.assign(n, false);
  return d;
}

CqlSettings SmallCql(uint64_t seed) {
  CqlSettings s;
  s.hidden = {64, 64};
  s.batch_size = 128;
  s.gamma = 0.9f;
  s.lr = 1e-3f;
  s.seed = seed;
  return s;
}

// Mean over the dataset states of Q(s, uniform a) - Q(s, a_data): how far the critic ranks actions
// the data never show below (negative) or above (positive) the data's own.
template <class Q>
double OutOfDataGap(Q&& q_value, const Narrow& d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int n = 500;
  Matrix obs = d.obs.topRows(n), random_action(n, 1);
  for (int i = 0; i < n; ++i) random_action(i, 0) = u(rng);
  return (q_value(obs, random_action) - q_value(obs, d.action.topRows(n))).mean();
}

TEST(Cql, OutOfDataQIsBelowPlainSacOnTheSameData) {
  const Narrow d = MakeNarrow(5000, 7);
  const int steps = 1500;
  Cql cql(2, 1, SmallCql(0));
  cql.SetDataset(d.obs, d.action, d.reward, d.next_obs, d.terminated);
  SacSettings sac_settings;
  sac_settings.hidden = {64, 64};
  sac_settings.batch_size = 128;
  sac_settings.gamma = 0.9f;
  sac_settings.lr = 1e-3f;
  sac_settings.buffer_size = 5000;
  Sac sac(2, 1, sac_settings);
  for (int i = 0; i < 5000; ++i) {
    const double o[2] = {d.obs(i, 0), d.obs(i, 1)}, o2[2] = {d.next_obs(i, 0), d.next_obs(i, 1)};
    const double a = d.action(i, 0);
    sac.Observe(o, &a, d.reward[i], o2, false);
  }
  for (int i = 0; i < steps; ++i) {
    cql.Update();
    sac.Update();
  }
  const double cql_gap = OutOfDataGap([&](const Matrix& o, const Matrix& a) { return cql.QValue(o, a); }, d, 1);
  const double sac_gap = OutOfDataGap([&](const Matrix& o, const Matrix& a) { return sac.QValue(o, a); }, d, 1);
  std::printf("out-of-data gap Q(s, uniform) - Q(s, a_data): CQL %.3f, SAC %.3f\n", cql_gap, sac_gap);
  // the true gap is about -4 E[(a - 0.5 s_0)^2] ~ -1.4 for an exact Q; CQL should be lower still,
  // and clearly below plain SAC, which extrapolates off the data
  EXPECT_LT(cql_gap, sac_gap - 1.0) << "cql " << cql_gap << ", sac " << sac_gap;
  EXPECT_LT(cql_gap, 0.0);
}

TEST(Cql, UpdateDoesNotAllocateAfterTheFirst) {
  const Narrow d = MakeNarrow(1000, 3);
  CqlSettings s = SmallCql(1);
  s.batch_size = 32;
  Cql cql(2, 1, s);
  cql.SetDataset(d.obs, d.action, d.reward, d.next_obs, d.terminated);
  cql.Update();
  testing::AllocationCounter counter;
  for (int i = 0; i < 3; ++i) cql.Update();
  EXPECT_EQ(counter.count(), 0u);
}

TEST(Cql, TwoThreadsGiveBitwiseTheSameNetworks) {
  const Narrow d = MakeNarrow(1000, 4);
  CqlSettings s = SmallCql(2);
  s.batch_size = 32;
  Cql one(2, 1, s);
  s.threads = 2;
  Cql two(2, 1, s);
  one.SetDataset(d.obs, d.action, d.reward, d.next_obs, d.terminated);
  two.SetDataset(d.obs, d.action, d.reward, d.next_obs, d.terminated);
  for (int i = 0; i < 5; ++i) {
    one.Update();
    two.Update();
  }
  EXPECT_EQ(one.critic(1).parameters(), two.critic(1).parameters());
  EXPECT_EQ(one.actor().net().parameters(), two.actor().net().parameters());
}

TEST(Cql, RejectsBadDataAndSettings) {
  Narrow d = MakeNarrow(100, 5);
  Cql cql(2, 1, SmallCql(0));
  EXPECT_THROW(cql.Update(), std::logic_error);
  Matrix wide = d.action;
  wide(3, 0) = 1.5f;
  EXPECT_THROW(cql.SetDataset(d.obs, wide, d.reward, d.next_obs, d.terminated), std::invalid_argument);
  EXPECT_THROW(cql.SetDataset(d.obs.topRows(50), d.action, d.reward, d.next_obs, d.terminated), std::invalid_argument);
  d.reward[0] = NAN;
  EXPECT_THROW(cql.SetDataset(d.obs, d.action, d.reward, d.next_obs, d.terminated), std::invalid_argument);
  CqlSettings bad;
  bad.num_sampled = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(Cql, ClipGradientNormBoundsTheNorm) {
  Vector g = Vector::Constant(4, 3.0f);  // norm 6
  EXPECT_NEAR(ClipGradientNorm(g, 1.0f), 6.0, 1e-6);
  EXPECT_NEAR(g.norm(), 1.0, 1e-5);
  Vector small = Vector::Constant(4, 0.1f);
  ClipGradientNorm(small, 1.0f);
  EXPECT_FLOAT_EQ(small[0], 0.1f);
}

}  // namespace
}  // namespace copac::rl
