#include "copac/gradient_search.h"

#include <cmath>

#include <gtest/gtest.h>

#include "copac/brain_model.h"
#include "copac/grid_search.h"
#include "support/alloc_counter.h"

namespace copac {
namespace {

// f_hat fitted to a smooth brain of (obs, two stimulation channels), and two random critics:
// the kind of objective CopAC's argmax faces.
struct Problem {
  Problem() : model(3, 2, {-1.0}, {1.0}, BrainModelSettings{}, 4) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> o(-1, 1), c(-5, 5);
    for (int i = 0; i < 2000; ++i) {
      const double obs[3] = {o(rng), o(rng), o(rng)}, stim[2] = {c(rng), c(rng)};
      const double a = std::tanh(obs[0] + 0.4 * stim[0] - 0.25 * stim[1] + 0.05 * stim[0] * stim[1]);
      model.Add(obs, stim, &a);
    }
    model.Fit();
    for (int i = 0; i < 2; ++i) {
      critic[i] = nn::Mlp(nn::MlpSettings{{4, 32, 32, 1}});
      std::mt19937_64 init(10 + i);
      critic[i].InitUniform(init);
    }
  }
  BrainModel model;
  nn::Mlp critic[2] = {nn::Mlp(nn::MlpSettings{{4, 1}}), nn::Mlp(nn::MlpSettings{{4, 1}})};
};

TEST(GradientSearch, MatchesTheGridOnTwoChannels) {
  Problem p;
  GridSearch grid(3, 2, 100, 5.0);
  GradientSearch search(3, 2, 5.0, GradientSearchSettings{});
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> o(-1, 1);
  int matched = 0;
  const int states = 300;
  for (int s = 0; s < states; ++s) {
    const double obs[3] = {o(rng), o(rng), o(rng)};
    double c_grid[2], c_grad[2];
    const double v_grid = grid.Argmax(obs, p.model.net(), p.critic[0], p.critic[1], c_grid);
    const double v_grad = search.Argmax(obs, p.model.net(), p.critic[0], p.critic[1], c_grad);
    EXPECT_LE(std::abs(c_grad[0]), 5.0);
    EXPECT_LE(std::abs(c_grad[1]), 5.0);
    matched += v_grad >= v_grid - 1e-3;
  }
  EXPECT_GE(matched, states * 99 / 100) << matched << " of " << states;
}

TEST(GradientSearch, WorksWhereTheGridCannotAndDoesNotAllocate) {
  // sixteen channels (the bryan preset): 100^16 grid points are out of the question
  BrainModel model(3, 16, {-1.0}, {1.0}, BrainModelSettings{}, 1);
  nn::Mlp q(nn::MlpSettings{{4, 32, 32, 1}});
  std::mt19937_64 init(3);
  q.InitUniform(init);
  GradientSearch search(3, 16, 5.0, GradientSearchSettings{});
  const double obs[3] = {0.2, -0.1, 0.5};
  double stim[16], zero[16] = {};
  const double best = search.Argmax(obs, model.net(), q, q, stim);
  for (double c : stim) ASSERT_LE(std::abs(c), 5.0);
  // never worse than no stimulation (c = 0 is one of the starts)
  GradientSearch no_steps(3, 16, 5.0, GradientSearchSettings{1, 0, 0.1, 0});
  EXPECT_GE(best, no_steps.Argmax(obs, model.net(), q, q, zero));
  testing::AllocationCounter counter;
  search.Argmax(obs, model.net(), q, q, stim);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_THROW(GradientSearch(3, 2, 5.0, GradientSearchSettings{0}), std::invalid_argument);
}

}  // namespace
}  // namespace copac
