#include "copac/oracle_policy.h"

#include <stdexcept>
#include <string>

#include "copac/grid_search.h"

namespace copac {

GradientSearchSettings OracleGradientSettings() {
  GradientSearchSettings s;
  s.starts = 4;
  s.iterations = 20;
  return s;
}

std::unique_ptr<StimSearch> MakeOracleSearch(int obs_dim, int stim_dim, double amplitude) {
  if (stim_dim <= 2) return std::make_unique<GridSearch>(obs_dim, stim_dim, 100, amplitude);
  return std::make_unique<GradientSearch>(obs_dim, stim_dim, amplitude, OracleGradientSettings());
}

GreedyOraclePolicy::GreedyOraclePolicy(nn::Mlp response, const nn::Mlp& q1, const nn::Mlp& q2,
                                       std::unique_ptr<StimSearch> search)
    : response_(std::move(response)), q1_(q1), q2_(q2), search_(std::move(search)) {
  if (!search_) throw std::invalid_argument("GreedyOraclePolicy needs a stimulation search");
  const int inputs = search_->obs_dim() + search_->stim_dim();
  if (response_.input_size() != inputs) {
    throw std::invalid_argument("GreedyOraclePolicy: the brain's response network takes " +
                                std::to_string(response_.input_size()) + " inputs, the search " +
                                std::to_string(inputs) + " (obs_dim + stim_dim)");
  }
}

void GreedyOraclePolicy::Act(const double* obs, bool, double* stim) {
  last_value_ = search_->Argmax(obs, response_, q1_, q2_, stim);
}

}  // namespace copac
