// The planning bound of an injury: model-predictive control with the true brain and the true
// simulator. At every decision the world task's exact state is copied into a planning instance
// of the task, the cross-entropy method searches stimulation sequences of `horizon` steps by
// their simulated return, and the first stimulation of the best sequence is applied; the
// sequence's mean shifts by one step to warm-start the next decision. It bounds what any
// coprocessor could do through these channels within the horizon, where the greedy oracle
// bounds a coprocessor that maximises the world critic one step at a time, as CopAC does.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "copac/coprocessor.h"
#include "copac/stimulation_policy.h"
#include "nn/mlp.h"
#include "base/random.h"

namespace copac {

struct PlanningOracleSettings {
  int horizon = 40;     // stimulation steps planned ahead
  int population = 64;  // sequences per CEM iteration
  int elites = 8;       // the best sequences the next distribution is fitted to
  int iterations = 4;   // CEM iterations per decision
  uint64_t seed = 0;    // the sampling stream (restarts with every episode)
  // Throws std::invalid_argument naming the field, its bound and its value.
  void Validate() const;
};

class PlanningOraclePolicy : public StimulationPolicy {
 public:
  // world: the M-bar the policy acts in (its task's state is read at every decision; it must
  // outlive the policy). planner: a second instance of the same task. response: the brain's
  // exact response network (brain::Brain::ResponseNetwork), so the brain must be memoryless.
  PlanningOraclePolicy(CoprocessorMdp& world, std::unique_ptr<sim::Task> planner, nn::Mlp response, double amplitude,
                       PlanningOracleSettings settings);

  void Act(const double* obs, bool training, double* stim) override;
  void Observe(const Transition&) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return planner_->spec().obs_dim; }
  int stim_dim() const override { return stim_dim_; }

 private:
  // The simulated return of one stimulation sequence (horizon x stim_dim, row-major) from the
  // state in snapshot_.
  double Rollout(const double* obs, const float* sequence);

  CoprocessorMdp& world_;
  std::unique_ptr<sim::Task> planner_;
  nn::Mlp response_;
  double amplitude_;
  PlanningOracleSettings settings_;
  int stim_dim_;
  copac::Rng rng_;
  std::string snapshot_;
  nn::Matrix samples_, noise_;  // population x (horizon * stim_dim)
  nn::RowVector mean_, std_;
  nn::Vector returns_;
  std::vector<int> order_;
  nn::Matrix input_;
  nn::MlpWorkspace ws_;
  sim::Vec obs_, action_;
};

}  // namespace copac
