// The greedy oracle bound of an injury: stimulate with argmax_c min(Q1, Q2)(s, f(s, c)) where f
// is the true injured brain, not the learned f-hat. It is what CopAC without Q calibration would
// do with a perfect brain model; a run that reaches it has no brain-model deficit left, and an
// injury whose bound stays near the injured line cannot be helped through these electrodes by a
// greedy coprocessor (docs/spec.md, "The oracle bound").
#pragma once

#include <memory>

#include "copac/gradient_search.h"
#include "copac/stim_search.h"
#include "copac/stimulation_policy.h"
#include "nn/mlp.h"

namespace copac {

// The oracle's search: the reference's grid (100 per dimension) up to two channels, above that a
// gradient search with a larger budget than CopAC's embedded default (4 starts of 20 steps; the
// bound is computed offline), which reaches the grid's objective on the true brain at d = 2.
GradientSearchSettings OracleGradientSettings();
std::unique_ptr<StimSearch> MakeOracleSearch(int obs_dim, int stim_dim, double amplitude);

class GreedyOraclePolicy : public StimulationPolicy {
 public:
  // response: the brain's exact response network f(s, c) -> world action in [-1, 1] units
  // (brain::Brain::ResponseNetwork). search: over the stimulation box, for obs_dim and the
  // response's stimulation inputs. Throws std::invalid_argument if the networks do not fit.
  GreedyOraclePolicy(nn::Mlp response, const nn::Mlp& q1, const nn::Mlp& q2, std::unique_ptr<StimSearch> search);

  void Act(const double* obs, bool training, double* stim) override;
  // The oracle knows the brain: it learns nothing from transitions.
  void Observe(const Transition&) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return search_->obs_dim(); }
  int stim_dim() const override { return search_->stim_dim(); }

  // min(Q1, Q2) at the last decision, for tests and logs.
  double last_value() const { return last_value_; }

 private:
  nn::Mlp response_, q1_, q2_;
  std::unique_ptr<StimSearch> search_;
  double last_value_ = 0.0;
};

}  // namespace copac
