// Stimulation argmax by the cross-entropy method: sample a population from a diagonal Gaussian
// (clipped to the box), refit the Gaussian to the best samples, repeat; keep the best sample seen.
// Derivative-free, so it also serves objectives whose gradient is uninformative (saturated tanh).
#pragma once

#include "copac/stim_objective.h"
#include "copac/stim_search.h"
#include "base/random.h"

namespace copac {

struct CemSearchSettings {
  int population = 64;
  int elites = 6;
  int iterations = 6;
  double min_std = 0.01;  // as a fraction of the box's half-width
  uint64_t seed = 0;      // the sampling stream restarts from it at every decision
  void Validate() const;  // throws std::invalid_argument naming the field
};

class CemSearch : public StimSearch {
 public:
  CemSearch(int obs_dim, int stim_dim, double amplitude, CemSearchSettings settings = {});

  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) override;

  int obs_dim() const override { return objective_.obs_dim(); }
  int stim_dim() const override { return objective_.stim_dim(); }

 private:
  double amplitude_;
  CemSearchSettings settings_;
  StimObjective objective_;
  copac::Rng rng_;
  nn::Matrix samples_, noise_;
  nn::RowVector mean_, std_;
  std::vector<int> order_;
};

}  // namespace copac
