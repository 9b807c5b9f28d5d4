#include "copac/planning_oracle.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace copac {

void PlanningOracleSettings::Validate() const {
  const FieldCheck check("PlanningOracleSettings");
  check.Require(horizon >= 1, "horizon", ">= 1", horizon);
  check.Require(population >= 2, "population", ">= 2", population);
  check.Require(elites >= 1 && elites <= population, "elites", "in [1, population]", elites);
  check.Require(iterations >= 1, "iterations", ">= 1", iterations);
}

PlanningOraclePolicy::PlanningOraclePolicy(CoprocessorMdp& world, std::unique_ptr<sim::Task> planner, nn::Mlp response,
                                           double amplitude, PlanningOracleSettings settings)
    : world_(world),
      planner_(std::move(planner)),
      response_(std::move(response)),
      amplitude_(amplitude),
      settings_((settings.Validate(), settings)),
      stim_dim_(world.stim_dim()) {
  const sim::TaskSpec& spec = world_.task().spec();
  if (!planner_ || planner_->spec().id != spec.id) {
    throw std::invalid_argument("PlanningOraclePolicy needs a planning instance of the world's task " + spec.id);
  }
  if (response_.input_size() != spec.obs_dim + stim_dim_ || response_.output_size() != spec.act_dim) {
    throw std::invalid_argument(
        "PlanningOraclePolicy: the response network maps " + std::to_string(response_.input_size()) + " inputs to " +
        std::to_string(response_.output_size()) + " actions; " + spec.id + " with " + std::to_string(stim_dim_) +
        " channels needs " + std::to_string(spec.obs_dim + stim_dim_) + " and " + std::to_string(spec.act_dim));
  }
  if (!(amplitude > 0)) throw std::invalid_argument("PlanningOraclePolicy needs amplitude > 0");
  planner_->SetPerturbation(world_.task().perturbation());  // plan in the world the policy acts in
  const int length = settings_.horizon * stim_dim_;
  samples_.resize(settings_.population, length);
  noise_.resize(settings_.population, length);
  mean_ = nn::RowVector::Zero(length);
  std_.resize(length);
  returns_.resize(settings_.population);
  order_.resize(settings_.population);
  input_.resize(1, spec.obs_dim + stim_dim_);
  obs_.resize(spec.obs_dim);
  action_.resize(spec.act_dim);
}

double PlanningOraclePolicy::Rollout(const double* obs, const float* sequence) {
  const sim::TaskSpec& spec = planner_->spec();
  nn::BinaryReader reader(snapshot_, "planning oracle snapshot");
  planner_->LoadState(reader);
  for (int i = 0; i < spec.obs_dim; ++i) obs_[i] = obs[i];
  double total = 0.0;
  for (int t = 0; t < settings_.horizon; ++t) {
    for (int i = 0; i < spec.obs_dim; ++i) input_(0, i) = static_cast<float>(obs_[i]);
    for (int k = 0; k < stim_dim_; ++k) input_(0, spec.obs_dim + k) = sequence[t * stim_dim_ + k];
    const nn::Matrix& unit = response_.Forward(input_, ws_);
    for (int j = 0; j < spec.act_dim; ++j) {
      action_[j] = spec.act_low[j] + 0.5 * (unit(0, j) + 1.0) * (spec.act_high[j] - spec.act_low[j]);
    }
    const sim::StepResult r = planner_->Step(action_, obs_);
    if (r.unstable) return -INFINITY;  // a sequence that breaks the simulation never wins
    total += r.reward;
    if (r.terminated || r.truncated) break;
  }
  return total;
}

void PlanningOraclePolicy::Act(const double* obs, bool, double* stim) {
  // a new episode restarts the plan and the sampling stream
  if (world_.task().elapsed_steps() == 0) {
    mean_.setZero();
    rng_.seed(settings_.seed);
  }
  nn::BinaryWriter writer;
  world_.task().SaveState(writer);
  snapshot_ = writer.bytes();
  const float amp = static_cast<float>(amplitude_);
  std_.setConstant(amp);
  const int length = static_cast<int>(mean_.size());
  nn::RowVector best_sequence = mean_;
  double best = -INFINITY;
  for (int it = 0; it < settings_.iterations; ++it) {
    copac::FillStandardNormal(rng_, noise_.data(), noise_.size());
    samples_ = (noise_.array().rowwise() * std_.array()).rowwise() + mean_.array();
    samples_.row(0) = mean_;  // the warm-started plan always competes
    samples_ = samples_.cwiseMax(-amp).cwiseMin(amp);
    for (int i = 0; i < settings_.population; ++i) {
      returns_[i] = static_cast<float>(Rollout(obs, samples_.row(i).data()));  // rows are contiguous
    }
    std::iota(order_.begin(), order_.end(), 0);
    std::partial_sort(order_.begin(), order_.begin() + settings_.elites, order_.end(),
                      [&](int a, int b) { return returns_[a] > returns_[b]; });
    if (returns_[order_[0]] > best) {
      best = returns_[order_[0]];
      best_sequence = samples_.row(order_[0]);
    }
    mean_.setZero();
    for (int e = 0; e < settings_.elites; ++e) mean_ += samples_.row(order_[e]) / settings_.elites;
    std_.setZero();
    for (int e = 0; e < settings_.elites; ++e) std_.array() += (samples_.row(order_[e]) - mean_).array().square();
    std_ = (std_ / settings_.elites).cwiseSqrt().cwiseMax(0.05f * amp);
  }
  for (int k = 0; k < stim_dim_; ++k) stim[k] = best_sequence[k];
  // warm start: the best plan shifted by one step, zero stimulation at its end
  mean_.head(length - stim_dim_) = best_sequence.tail(length - stim_dim_);
  mean_.tail(stim_dim_).setZero();
}

}  // namespace copac
