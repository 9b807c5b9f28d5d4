// The reference's stimulation argmax (docs/spec.md §6): every point of a regular grid over
// [-amplitude, amplitude]^d, c* = the best of them. Evaluated in equal chunks that stay in cache.
#pragma once

#include <memory>

#include "copac/stim_objective.h"
#include "copac/stim_search.h"

namespace copac {

class GridSearch : public StimSearch {
 public:
  // points_per_dim^stim_dim candidates (100 per dimension for acting, 50 for Q targets).
  GridSearch(int obs_dim, int stim_dim, int points_per_dim, double amplitude);

  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) override;

  long size() const { return size_; }
  const nn::Matrix& candidates() const { return grid_; }  // size() x stim_dim, then padding rows
  int obs_dim() const override { return objective_->obs_dim(); }
  int stim_dim() const override { return objective_->stim_dim(); }

 private:
  long size_;
  nn::Matrix grid_;
  std::unique_ptr<StimObjective> objective_;  // one chunk of candidates
};

}  // namespace copac
