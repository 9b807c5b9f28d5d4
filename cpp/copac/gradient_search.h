// Stimulation argmax by multi-start projected gradient ascent (docs/spec.md §6's alternative to the grid
// for stim_dim > 3). A fixed set of screening points (c = 0 and quasi-random points over the box)
// is evaluated as one batch; the best few become the starts, which then climb together as one
// small batch, differentiating through the critics and f_hat. Each start has its own step length,
// grown after an improving step and halved (with the step undone) after a worsening one. The
// algorithm itself lives in copac/screened_ascent.h, shared with the deployable controller.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "copac/screened_ascent.h"
#include "copac/stim_objective.h"
#include "copac/stim_search.h"

namespace copac {

// The search's shape (screen, starts, iterations, step: copac/screened_ascent.h) and the seed of
// its screening points; aggregate-initialised in that order.
struct GradientSearchSettings : ScreenedAscentShape {
  uint64_t seed = 0;      // places the screening points
  void Validate() const;  // throws std::invalid_argument naming the field
};

// The screening points: row 0 is c = 0, the others uniform over [-amplitude, amplitude]^stim_dim
// from `seed` (the gradient and L-BFGS searches start from the same ones).
nn::Matrix ScreeningPoints(int screen, int stim_dim, double amplitude, uint64_t seed);

class GradientSearch : public StimSearch {
 public:
  GradientSearch(int obs_dim, int stim_dim, double amplitude, GradientSearchSettings settings = {});

  double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) override;

  int obs_dim() const override { return climb_.obs_dim(); }
  int stim_dim() const override { return climb_.stim_dim(); }

 private:
  double amplitude_;
  GradientSearchSettings settings_;
  nn::Matrix screen_points_;
  StimObjective screen_, climb_;
  ScreenedAscentScratch scratch_;
};

}  // namespace copac
