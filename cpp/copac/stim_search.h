// The stimulation argmax of docs/spec.md §6: c* = argmax over c in [-amplitude, amplitude]^d of
// min(Q1, Q2)(s, f_hat(s, c)). Four ways to search: the reference's exhaustive grid, multi-start
// gradient ascent, the cross-entropy method and L-BFGS (Ceres, the analysis path); the last three
// also work where no grid fits (d = 16).
#pragma once

#include <memory>
#include <string>

#include "nn/mlp.h"

namespace copac {

class StimSearch {
 public:
  virtual ~StimSearch() = default;
  // Writes the best stimulation found (stim_dim entries, inside the box) and returns its
  // objective. Deterministic for a given input; allocation-free after the first call.
  // Throws std::invalid_argument if the networks do not fit the search's dimensions.
  virtual double Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                        double* stim) = 0;
  // Solves that ended without converging (their best point is still returned); only the L-BFGS
  // search runs a solver that can.
  virtual long not_converged() const { return 0; }
  // Sets that count, for an agent restored from a checkpoint (only a search that can count has one).
  virtual void set_not_converged(long) {}
  virtual int obs_dim() const = 0;
  virtual int stim_dim() const = 0;
};

enum class StimSearchKind { kGrid, kGradient, kCem, kLbfgs };

// "grid", "gradient", "cem" or "lbfgs"; throws std::invalid_argument listing these otherwise.
StimSearchKind ParseStimSearchKind(const std::string& name);
// The name ParseStimSearchKind reads back.
const char* StimSearchName(StimSearchKind kind);

// A search with its default settings; grid_points is the grid's points per dimension.
std::unique_ptr<StimSearch> MakeStimSearch(StimSearchKind kind, int obs_dim, int stim_dim, double amplitude,
                                           int grid_points);

}  // namespace copac
