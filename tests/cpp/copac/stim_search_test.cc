#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "copac/brain_model.h"
#include "copac/cem_search.h"
#include "copac/gradient_search.h"
#include "copac/grid_search.h"
#include "copac/lbfgs_search.h"
#include "copac/stim_objective.h"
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

// How often `search` reaches the 100-per-dimension grid's objective (within 1e-3) on 300 states.
int MatchesTheGrid(StimSearch& search, const Problem& p) {
  GridSearch grid(3, 2, 100, 5.0);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> o(-1, 1);
  int matched = 0;
  for (int s = 0; s < 300; ++s) {
    const double obs[3] = {o(rng), o(rng), o(rng)};
    double c_grid[2], c[2];
    const double v_grid = grid.Argmax(obs, p.model.net(), p.critic[0], p.critic[1], c_grid);
    const double v = search.Argmax(obs, p.model.net(), p.critic[0], p.critic[1], c);
    EXPECT_LE(std::abs(c[0]), 5.0);
    EXPECT_LE(std::abs(c[1]), 5.0);
    matched += v >= v_grid - 1e-3;
  }
  return matched;
}

TEST(StimObjective, GradientMatchesFiniteDifferences) {
  Problem p;
  StimObjective objective(3, 2, 5);
  const double obs[3] = {0.3, -0.2, 0.6};
  objective.SetState(obs, p.model.net());
  nn::Matrix c(5, 2);
  c << 0.5, -1.0, 2.0, 3.0, -4.0, 0.1, 1.5, 1.5, -2.5, -0.7;
  objective.Evaluate(c, p.model.net(), p.critic[0], p.critic[1], true);
  const nn::Matrix grad = objective.gradient();
  const float h = 1e-2f;
  for (int k = 0; k < 2; ++k) {
    nn::Matrix plus = c, minus = c;
    plus.col(k).array() += h;
    minus.col(k).array() -= h;
    objective.Evaluate(plus, p.model.net(), p.critic[0], p.critic[1], false);
    const nn::Vector up = objective.value();
    objective.Evaluate(minus, p.model.net(), p.critic[0], p.critic[1], false);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(grad(i, k), (up[i] - objective.value()[i]) / (2 * h), 2e-3 + 0.02 * std::abs(grad(i, k)))
          << "row " << i << " channel " << k;
    }
  }
}

TEST(GridSearch, FindsTheBestCandidateAndRejectsWrongNetworks) {
  Problem p;
  GridSearch grid(3, 2, 7, 5.0);
  EXPECT_EQ(grid.size(), 49);
  const double obs[3] = {0.1, 0.2, -0.3};
  double c[2];
  const double best = grid.Argmax(obs, p.model.net(), p.critic[0], p.critic[1], c);
  StimObjective all(3, 2, 49);
  all.SetState(obs, p.model.net());
  all.Evaluate(grid.candidates().topRows(49), p.model.net(), p.critic[0], p.critic[1], false);
  EXPECT_FLOAT_EQ(best, all.value().maxCoeff());
  nn::Mlp wrong(nn::MlpSettings{{5, 1}});
  EXPECT_THROW(grid.Argmax(obs, p.model.net(), wrong, wrong, c), std::invalid_argument);
  EXPECT_THROW(GridSearch(3, 16, 100, 5.0), std::invalid_argument);  // 100^16 candidates
}

TEST(GradientSearch, MatchesTheGridOnTwoChannels) {
  Problem p;
  GradientSearch search(3, 2, 5.0);
  const int matched = MatchesTheGrid(search, p);
  EXPECT_GE(matched, 297) << matched << " of 300";
}

TEST(LbfgsSearch, MatchesTheGridOnTwoChannels) {
  Problem p;
  LbfgsSearch search(3, 2, 5.0);
  const int matched = MatchesTheGrid(search, p);
  EXPECT_GE(matched, 297) << matched << " of 300";
  RecordProperty("matched", matched);
}

TEST(CemSearch, MatchesTheGridOnTwoChannels) {
  Problem p;
  CemSearch search(3, 2, 5.0);
  const int matched = MatchesTheGrid(search, p);
  EXPECT_GE(matched, 297) << matched << " of 300";
}

// sixteen channels (the bryan preset): 100^16 grid points are out of the question
void WorksOnSixteenChannels(StimSearch& search, bool allocation_free = true) {
  BrainModel model(3, 16, {-1.0}, {1.0}, BrainModelSettings{}, 1);
  nn::Mlp q(nn::MlpSettings{{4, 32, 32, 1}});
  std::mt19937_64 init(3);
  q.InitUniform(init);
  const double obs[3] = {0.2, -0.1, 0.5};
  double stim[16], zero[16] = {};
  const double best = search.Argmax(obs, model.net(), q, q, stim);
  for (double c : stim) ASSERT_LE(std::abs(c), 5.0);
  // never worse than no stimulation
  StimObjective at_zero(3, 16, 1);
  at_zero.SetState(obs, model.net());
  at_zero.Evaluate(Eigen::Map<const Eigen::RowVectorXd>(zero, 16).cast<float>(), model.net(), q, q, false);
  EXPECT_GE(best, at_zero.value()[0]);
  if (!allocation_free) return;
  testing::AllocationCounter counter;
  search.Argmax(obs, model.net(), q, q, stim);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(GradientSearch, WorksOnSixteenChannelsWithoutAllocating) {
  GradientSearch search(3, 16, 5.0);
  WorksOnSixteenChannels(search);
  EXPECT_THROW(GradientSearch(3, 2, 5.0, GradientSearchSettings{0}), std::invalid_argument);
  EXPECT_THROW(GradientSearch(3, 2, 5.0, GradientSearchSettings{8, 9}), std::invalid_argument);
}

TEST(CemSearch, WorksOnSixteenChannelsWithoutAllocating) {
  CemSearch search(3, 16, 5.0);
  WorksOnSixteenChannels(search);
  EXPECT_THROW(CemSearch(3, 2, 5.0, CemSearchSettings{64, 65}), std::invalid_argument);
}

// the analysis path: it allocates (Ceres), so only the result is checked
TEST(LbfgsSearch, WorksOnSixteenChannelsAndBeatsItsScreening) {
  LbfgsSearch search(3, 16, 5.0);
  WorksOnSixteenChannels(search, /*allocation_free=*/false);
  EXPECT_THROW(LbfgsSearch(3, 2, 5.0, LbfgsSearchSettings{8, 9}), std::invalid_argument);
  EXPECT_THROW(LbfgsSearch(3, 2, -1.0), std::invalid_argument);
  // never below the best screening point, from which it starts
  BrainModel model(3, 16, {-1.0}, {1.0}, BrainModelSettings{}, 2);
  nn::Mlp q(nn::MlpSettings{{4, 32, 32, 1}});
  std::mt19937_64 init(4);
  q.InitUniform(init);
  StimObjective screen(3, 16, 128);
  const nn::Matrix points = ScreeningPoints(128, 16, 5.0, 0);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> o(-1, 1);
  int better = 0;
  for (int s = 0; s < 20; ++s) {
    const double obs[3] = {o(rng), o(rng), o(rng)};
    double stim[16];
    const double v = search.Argmax(obs, model.net(), q, q, stim);
    screen.SetState(obs, model.net());
    screen.Evaluate(points, model.net(), q, q, false);
    EXPECT_GE(v, screen.value().maxCoeff());
    better += v > screen.value().maxCoeff() + 1e-4;
  }
  EXPECT_GE(better, 15) << "L-BFGS should climb from the screening points";
  EXPECT_EQ(search.counters().solves, 2 * 21);
}

TEST(StimSearch, TheBuiltInSearchesAreMadeByName) {
  const std::vector<std::string> names = StimSearchNames();
  ASSERT_GE(names.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 4),
            (std::vector<std::string>{"grid", "gradient", "cem", "lbfgs"}));
  EXPECT_NE(dynamic_cast<LbfgsSearch*>(MakeStimSearch("lbfgs", 3, 2, 5.0, 50).get()), nullptr);
  EXPECT_NE(dynamic_cast<CemSearch*>(MakeStimSearch("cem", 3, 2, 5.0, 50).get()), nullptr);
  EXPECT_NE(dynamic_cast<GradientSearch*>(MakeStimSearch("gradient", 3, 2, 5.0, 50).get()), nullptr);
  auto grid = MakeStimSearch("grid", 3, 2, 5.0, 50);
  EXPECT_EQ(dynamic_cast<GridSearch&>(*grid).size(), 50 * 50);  // the grid takes grid_points
  EXPECT_EQ(grid->stim_dim(), 2);
  try {
    MakeStimSearch("annealing", 3, 2, 5.0, 50);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("unknown stimulation search 'annealing' (known: grid, gradient, cem, lbfgs", 0), 0u)
        << e.what();
  }
}

}  // namespace
}  // namespace copac
