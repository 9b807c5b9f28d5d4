#include "brain/mlp_brain.h"

#include <gtest/gtest.h>

#include "brain/lesion.h"

namespace copac::brain {
namespace {

nn::Mlp Actor(uint64_t seed) {
  nn::Mlp actor(nn::MlpSettings{{3, 32, 32, 2}});
  std::mt19937_64 rng(seed);
  actor.InitUniform(rng);
  return actor;
}

TEST(Lesion, PermutationAndCounts) {
  const std::vector<int> p = SeededPermutation(1024, 5);
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 1024; ++i) ASSERT_EQ(sorted[i], i);
  EXPECT_EQ(p, SeededPermutation(1024, 5));
  EXPECT_NE(p, SeededPermutation(1024, 6));
  EXPECT_EQ(LesionCount(0.5, 1024), 512);
  EXPECT_EQ(LesionCount(1.0, 1024), 1024);
  EXPECT_THROW(LesionCount(1.5, 10), std::invalid_argument);
  EXPECT_THROW(LesionCount(-0.1, 10), std::invalid_argument);
  EXPECT_THROW(LesionCount(std::nan(""), 10), std::invalid_argument);
}

TEST(MlpBrain, HealthyBrainIsTheActorsDeterministicPolicy) {
  const nn::Mlp actor = Actor(1);
  MlpBrain brain(actor, {-2.0}, {2.0}, MlpBrainSettings{0.0, 0, 2, 0});
  const double obs[3] = {0.3, -0.2, 1.5}, stim[2] = {0, 0};
  double action;
  brain.Act(obs, stim, &action);
  nn::Mlp copy = actor;
  nn::Matrix x(1, 3);
  x << 0.3f, -0.2f, 1.5f;
  EXPECT_NEAR(action, 2.0 * std::tanh(copy.Forward(x)(0, 0)), 1e-5);
}

TEST(MlpBrain, LesionsAreNestedAndFullLesionLeavesOnlyBiases) {
  const nn::Mlp actor = Actor(2);
  MlpBrain quarter(actor, {-1.0}, {1.0}, MlpBrainSettings{0.25, 9, 2, 0});
  MlpBrain half(actor, {-1.0}, {1.0}, MlpBrainSettings{0.5, 9, 2, 0});
  MlpBrain full(actor, {-1.0}, {1.0}, MlpBrainSettings{1.0, 9, 2, 0});
  EXPECT_EQ((quarter.lesion_mask().array() == 0).count(), 256);
  EXPECT_EQ((half.lesion_mask().array() == 0).count(), 512);
  // every weight the quarter lesion removed, the half lesion removed too
  EXPECT_TRUE(((quarter.lesion_mask().array() == 0) <= (half.lesion_mask().array() == 0)).all());
  EXPECT_EQ(full.net().weight(1).squaredNorm(), 0.0f);
  EXPECT_TRUE(full.net().bias(1) == actor.bias(1));
  EXPECT_TRUE(half.net().weight(0) == actor.weight(0));
  // the full lesion's hidden layer 2 is relu(b): the action no longer depends on the state
  const double a_obs[3] = {1, 2, 3}, b_obs[3] = {-3, 0.5, 0}, stim[2] = {0, 0};
  double a, b;
  full.Act(a_obs, stim, &a);
  full.Act(b_obs, stim, &b);
  EXPECT_DOUBLE_EQ(a, b);
}

TEST(MlpBrain, StimulationAddsToChosenUnits) {
  const nn::Mlp actor = Actor(3);
  MlpBrain brain(actor, {-1.0}, {1.0}, MlpBrainSettings{0.5, 1, 3, 4});
  const auto& units = brain.stim_units();
  ASSERT_EQ(units.size(), 3u);
  EXPECT_TRUE(std::is_sorted(units.begin(), units.end()));
  EXPECT_EQ(std::adjacent_find(units.begin(), units.end()), units.end());
  const double obs[3] = {0.1, 0.2, 0.3}, none[3] = {0, 0, 0}, some[3] = {2.0, 0, 0};
  double a0, a1;
  brain.Act(obs, none, &a0);
  brain.Act(obs, some, &a1);
  // expected change: head weight of that unit times 2, through tanh
  EXPECT_NE(a0, a1);
  EXPECT_THROW(MlpBrain(actor, {-1.0}, {1.0}, MlpBrainSettings{0.0, 0, 33, 0}), std::invalid_argument);
  EXPECT_THROW(MlpBrain(actor, {-1.0}, {1.0}, MlpBrainSettings{1.2, 0, 2, 0}), std::invalid_argument);
  EXPECT_THROW(MlpBrain(actor, {-1.0, -1.0}, {1.0, 1.0}, MlpBrainSettings{}), std::invalid_argument);
}

TEST(MlpBrain, ResponseNetworkIsTheLesionedStimulatedBrain) {
  const nn::Mlp actor = Actor(3);
  MlpBrain brain(actor, {-2.0}, {2.0}, MlpBrainSettings{0.5, 7, 3, 9});
  std::unique_ptr<nn::Mlp> response = brain.ResponseNetwork();
  ASSERT_NE(response, nullptr);
  ASSERT_EQ(response->input_size(), 3 + 3);
  ASSERT_EQ(response->output_size(), 1);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> o(-2, 2), c(-5, 5);
  for (int trial = 0; trial < 200; ++trial) {
    const double obs[3] = {o(rng), o(rng), o(rng)}, stim[3] = {c(rng), c(rng), c(rng)};
    double action;
    brain.Act(obs, stim, &action);
    nn::Matrix x(1, 6);
    for (int i = 0; i < 3; ++i) x(0, i) = static_cast<float>(obs[i]);
    for (int k = 0; k < 3; ++k) x(0, 3 + k) = static_cast<float>(stim[k]);
    // the brain reports task units (box [-2, 2]); the response network [-1, 1] units
    EXPECT_NEAR(action / 2.0, response->Forward(x)(0, 0), 2e-5) << "trial " << trial;
  }
}

}  // namespace
}  // namespace copac::brain
