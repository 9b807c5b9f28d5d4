#include "copac/recurrent_oracle.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace copac {

void RecurrentOracleSettings::Validate() const {
  const FieldCheck check("RecurrentOracleSettings");
  check.Require(population >= 2, "population", ">= 2", population);
  check.Require(elites >= 1 && elites <= population, "elites", "in [1, population]", elites);
  check.Require(iterations >= 1, "iterations", ">= 1", iterations);
}

RecurrentOraclePolicy::RecurrentOraclePolicy(CoprocessorMdp& world, const nn::Mlp& q1, const nn::Mlp& q2,
                                             double amplitude, RecurrentOracleSettings settings)
    : world_(world), q1_(q1), q2_(q2), amplitude_(amplitude), settings_((settings.Validate(), settings)) {
  const sim::TaskSpec& spec = world_.task().spec();
  for (const nn::Mlp* q : {&q1_, &q2_}) {
    if (q->input_size() != spec.obs_dim + spec.act_dim || q->output_size() != 1) {
      throw std::invalid_argument("RecurrentOraclePolicy: a critic maps " + std::to_string(q->input_size()) +
                                  " inputs to " + std::to_string(q->output_size()) + "; " + spec.id + " needs " +
                                  std::to_string(spec.obs_dim + spec.act_dim) + " inputs to 1");
    }
  }
  if (!(amplitude > 0)) throw std::invalid_argument("RecurrentOraclePolicy needs amplitude > 0");
  const int d = stim_dim(), n = settings_.population;
  state_.resize(world_.brain().brain().state_size());
  samples_.resize(n, d);
  noise_.resize(n, d);
  critic_in_.resize(n, spec.obs_dim + spec.act_dim);
  mean_.resize(d);
  std_.resize(d);
  value_.resize(n);
  stim_.resize(d);
  applied_.resize(d);
  action_.resize(spec.act_dim);
  order_.resize(n);
}

void RecurrentOraclePolicy::Evaluate(const double* obs) {
  const sim::TaskSpec& spec = world_.task().spec();
  StimulatedBrain& brain = world_.brain();
  for (int i = 0; i < samples_.rows(); ++i) {
    for (int k = 0; k < stim_dim(); ++k) stim_[k] = samples_(i, k);
    brain.ActFrom(state_.data(), obs, stim_.data(), applied_.data(), action_.data());
    for (int j = 0; j < spec.obs_dim; ++j) critic_in_(i, j) = static_cast<float>(obs[j]);
    for (int j = 0; j < spec.act_dim; ++j) {
      const double unit = 2.0 * (action_[j] - spec.act_low[j]) / (spec.act_high[j] - spec.act_low[j]) - 1.0;
      critic_in_(i, spec.obs_dim + j) = static_cast<float>(unit);
    }
  }
  const nn::Matrix& v1 = q1_.Forward(critic_in_, ws_[0]);
  const nn::Matrix& v2 = q2_.Forward(critic_in_, ws_[1]);
  for (int i = 0; i < samples_.rows(); ++i) {
    const float v = std::fmin(v1(i, 0), v2(i, 0));
    value_[i] = std::isnan(v) ? -INFINITY : v;  // NaN never wins
  }
}

void RecurrentOraclePolicy::Act(const double* obs, bool, double* stim) {
  world_.brain().brain().SaveState(state_.data());
  const int d = stim_dim(), elites = settings_.elites;
  const float amp = static_cast<float>(amplitude_);
  rng_.seed(settings_.seed);
  mean_.setZero();
  std_.setConstant(amp);
  float best = -INFINITY;
  for (int k = 0; k < d; ++k) stim[k] = 0.0;
  for (int it = 0; it < settings_.iterations; ++it) {
    copac::FillStandardNormal(rng_, noise_.data(), noise_.size());
    samples_ = (noise_.array().rowwise() * std_.array()).rowwise() + mean_.array();
    samples_.row(0) = mean_;  // the current mean (zero stimulation at first) always competes
    samples_ = samples_.cwiseMax(-amp).cwiseMin(amp);
    Evaluate(obs);
    std::iota(order_.begin(), order_.end(), 0);
    std::partial_sort(order_.begin(), order_.begin() + elites, order_.end(),
                      [&](int a, int b) { return value_[a] > value_[b]; });
    if (value_[order_[0]] > best) {
      best = value_[order_[0]];
      for (int k = 0; k < d; ++k) stim[k] = samples_(order_[0], k);
    }
    mean_.setZero();
    for (int e = 0; e < elites; ++e) mean_ += samples_.row(order_[e]) / elites;
    std_.setZero();
    for (int e = 0; e < elites; ++e) std_.array() += (samples_.row(order_[e]) - mean_).array().square();
    std_ = (std_ / elites).cwiseSqrt().cwiseMax(0.01f * amp);
  }
  last_value_ = best;
}

}  // namespace copac
