// Stimulation argmax by L-BFGS (Ceres' GradientProblemSolver), the analysis path of docs/spec.md §6:
// the same objective as the other searches, J(c) = min(Q1, Q2)(s, f_hat(s, c)), maximised over the
// open box through c = amplitude * tanh(u), so the solver runs unconstrained in u. It starts from the
// best few of the gradient search's screening points (the same points for the same seed) and
// returns the best of every start and every solver end, so it is never worse than its screening.
//
// Unlike the grid, gradient and CEM searches this one allocates on every call (Ceres builds its
// problem and line-search state per solve): it serves analysis and large stimulation dimensions,
// not the embedded per-step path, where the gradient search stays the default.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "copac/stim_objective.h"
#include "copac/stim_search.h"

namespace copac {

struct LbfgsSearchSettings {
  int screen = 128;                  // screening points (GradientSearchSettings' meaning), c = 0 among them
  int starts = 2;                    // the best screening points L-BFGS starts from
  int max_iterations = 50;           // L-BFGS iterations per start
  int memory = 10;                   // L-BFGS history length (capped at stim_dim by Ceres' use)
  double function_tolerance = 1e-7;  // relative change in J that counts as converged
  uint64_t seed = 0;                 // places the screening points, as in GradientSearchSettings
  void Validate() const;             // throws std::invalid_argument naming the field
};

// What the solver did over all calls so far, so a caller (the agent, progress.csv) can report
// solves that ended without converging. Such solves still return the best point they saw.
struct LbfgsSearchCounters {
  long solves = 0;
  long not_converged = 0;  // Ceres ended on NO_CONVERGENCE (iteration limit) or FAILURE
};

class LbfgsSearch : public StimSearch {
 public:
  LbfgsSearch(int obs_dim, int stim_dim, double amplitude, LbfgsSearchSettings settings = {});
  ~LbfgsSearch() override;

  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) override;

  int obs_dim() const override { return screen_.obs_dim(); }
  int stim_dim() const override { return screen_.stim_dim(); }
  const LbfgsSearchCounters& counters() const { return counters_; }
  long not_converged() const override { return counters_.not_converged; }
  void set_not_converged(long count) override { counters_.not_converged = count; }

 private:
  double amplitude_;
  LbfgsSearchSettings settings_;
  nn::Matrix screen_points_;
  StimObjective screen_, one_;
  std::vector<int> order_;
  LbfgsSearchCounters counters_;
};

}  // namespace copac
