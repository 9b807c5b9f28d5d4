#include "rl/replay_buffer.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace copac::rl {
namespace {

// a buffer's checkpoint bytes, and those bytes read into another buffer
std::string Saved(const ReplayBuffer& buffer) {
  nn::BinaryWriter out;
  buffer.Serialize(out);
  return out.bytes();
}

void Load(ReplayBuffer& buffer, const std::string& saved) {
  nn::BinaryReader in(saved, "buffer");
  buffer.Deserialize(in);
}

TEST(ReplayBuffer, StoresWrapsAndSamplesStoredTransitions) {
  ReplayBuffer buffer(3, 2, 1);
  for (int i = 0; i < 5; ++i) {
    const double obs[2] = {double(i), -double(i)}, next[2] = {i + 0.5, 0}, act[1] = {0.1 * i};
    buffer.Add(obs, act, 10.0 * i, next, i == 4);
  }
  EXPECT_EQ(buffer.size(), 3);
  Rng rng(0);
  Batch batch;
  buffer.Sample(64, rng, batch);
  for (int k = 0; k < 64; ++k) {
    const float i = batch.obs(k, 0);
    EXPECT_GE(i, 2.0f);  // transitions 0 and 1 were overwritten
    EXPECT_FLOAT_EQ(batch.reward[k], 10.0f * i);
    EXPECT_FLOAT_EQ(batch.next_obs(k, 0), i + 0.5f);
    EXPECT_FLOAT_EQ(batch.not_done[k], i == 4.0f ? 0.0f : 1.0f);
  }
}

TEST(ReplayBuffer, SerializeRoundTripAndMismatch) {
  ReplayBuffer buffer(4, 1, 1);
  const double obs[1] = {1}, act[1] = {0.5};
  buffer.Add(obs, act, 2.0, obs, false);
  const std::string saved = Saved(buffer);
  ReplayBuffer restored(4, 1, 1);
  Load(restored, saved);
  EXPECT_EQ(restored.size(), 1);
  ReplayBuffer wrong(4, 2, 1);
  EXPECT_THROW(Load(wrong, saved), std::runtime_error);
  EXPECT_THROW(ReplayBuffer(0, 1, 1), std::invalid_argument);
  Batch batch;
  Rng rng(1);
  EXPECT_THROW(ReplayBuffer(2, 1, 1).Sample(4, rng, batch), std::logic_error);
}

// A full, wrapped buffer resumed with a larger capacity keeps its transitions and, once full
// again, overwrites them oldest first; a smaller capacity is refused.
TEST(ReplayBuffer, GrowsOnRestoreKeepingTheOldestFirst) {
  auto add = [](ReplayBuffer& buffer, int i) {
    const double obs[1] = {double(i)}, act[1] = {0.0};
    buffer.Add(obs, act, 10.0 * i, obs, false);
  };
  ReplayBuffer small(3, 1, 1);
  for (int i = 0; i < 5; ++i) add(small, i);  // holds 2, 3, 4; the next write goes to 2's slot
  const std::string saved = Saved(small);
  ReplayBuffer grown(5, 1, 1);
  Load(grown, saved);
  EXPECT_EQ(grown.size(), 3);
  for (int i = 5; i < 8; ++i) add(grown, i);  // 5 and 6 fill it; 7 replaces 2, the oldest
  EXPECT_EQ(grown.size(), 5);
  std::set<float> seen;
  Rng rng(0);
  Batch batch;
  grown.Sample(500, rng, batch);
  for (int k = 0; k < 500; ++k) {
    seen.insert(batch.obs(k, 0));
    EXPECT_FLOAT_EQ(batch.reward[k], 10.0f * batch.obs(k, 0));
  }
  EXPECT_EQ(seen, (std::set<float>{3, 4, 5, 6, 7}));
  ReplayBuffer shrunk(2, 1, 1);
  EXPECT_THROW(Load(shrunk, saved), std::runtime_error);
}

}  // namespace
}  // namespace copac::rl
