// The stimulation argmax of docs/spec.md §6: c* = argmax over c in [-amplitude, amplitude]^d of
// min(Q1, Q2)(s, f_hat(s, c)). Four ways to search: the reference's exhaustive grid, multi-start
// gradient ascent, the cross-entropy method and L-BFGS (Ceres, the analysis path); the last three
// also work where no grid fits (d = 16).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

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

// Builds a search for obs_dim observations and stim_dim channels in [-amplitude, amplitude]^d;
// grid_points is a grid's points per dimension (the other searches ignore it).
using StimSearchFactory =
    std::function<std::unique_ptr<StimSearch>(int obs_dim, int stim_dim, double amplitude, int grid_points)>;

// The search registered as `name` ("grid", "gradient", "cem", "lbfgs", or one a program adds) with
// its default settings. Throws std::invalid_argument for an unknown name, listing the known ones.
std::unique_ptr<StimSearch> MakeStimSearch(const std::string& name, int obs_dim, int stim_dim, double amplitude,
                                           int grid_points);
// The names MakeStimSearch knows: the built-in ones, then those added by RegisterStimSearch in
// order; as a list "grid, gradient, ..." for messages; whether `name` is one of them.
std::vector<std::string> StimSearchNames();
std::string StimSearchNameList();
bool IsStimSearch(const std::string& name);

// Adds a search of one's own (or a test's) under `name`; CopacSettings.search, the agent and the
// bindings know it from then on. Throws std::invalid_argument for an empty name, a name already
// known or an empty factory. Not thread-safe: register at start-up.
void RegisterStimSearch(const std::string& name, StimSearchFactory factory);

}  // namespace copac
