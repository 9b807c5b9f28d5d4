// The greedy oracle bound for a brain with internal state (the modular RNN): at every decision the
// brain's state is cloned and each candidate stimulation's world action is f evaluated one step
// from that state (StimulatedBrain::ActFrom, through the envelope's preview), so the search sees
// exactly what the stimulation would do without advancing the episode. The search is the
// cross-entropy method on min(Q1, Q2)(s, f(s, c)); the true brain has no gradient to climb.
#pragma once

#include <array>
#include <vector>

#include "copac/coprocessor.h"
#include "copac/stimulation_policy.h"
#include "nn/mlp.h"
#include "base/random.h"

namespace copac {

struct RecurrentOracleSettings {
  int population = 128;  // candidate stimulations per CEM iteration
  int elites = 10;       // the best candidates the next distribution is fitted to
  int iterations = 8;    // CEM iterations per decision
  uint64_t seed = 0;     // the sampling stream restarts from it at every decision
  // Throws std::invalid_argument naming the field, its bound and its value.
  void Validate() const;
};

class RecurrentOraclePolicy : public StimulationPolicy {
 public:
  // world: the M-bar the policy acts in; its brain's state is read at every decision (it must
  // outlive the policy). q1, q2: the world critics, (obs, action in [-1, 1] units) -> value.
  RecurrentOraclePolicy(CoprocessorMdp& world, const nn::Mlp& q1, const nn::Mlp& q2, double amplitude,
                        RecurrentOracleSettings settings);

  void Act(const double* obs, bool training, double* stim) override;
  void Observe(const Transition&) override {}
  void EndEpisode() override {}
  int obs_dim() const override { return world_.task().spec().obs_dim; }
  int stim_dim() const override { return world_.stim_dim(); }

  double last_value() const { return last_value_; }

 private:
  // value_(i) = min(Q1, Q2)(obs, f(state, obs, samples_.row(i))).
  void Evaluate(const double* obs);

  CoprocessorMdp& world_;
  nn::Mlp q1_, q2_;
  double amplitude_;
  RecurrentOracleSettings settings_;
  copac::Rng rng_;
  std::vector<double> state_;
  nn::Matrix samples_, noise_, critic_in_;
  nn::RowVector mean_, std_;
  nn::Vector value_;
  std::array<nn::MlpWorkspace, 2> ws_;
  sim::Vec stim_, applied_, action_;
  std::vector<int> order_;
  double last_value_ = 0.0;
};

}  // namespace copac
