#include "copac/cem_search.h"
#include "base/field_check.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace copac {

void CemSearchSettings::Validate() const {
  const FieldCheck check("CemSearchSettings");
  check.Require(population >= 2, "population", ">= 2", population);
  check.Require(elites >= 1 && elites <= population, "elites",
                "in [1, population = " + std::to_string(population) + "]", elites);
  check.Require(iterations >= 1, "iterations", ">= 1", iterations);
  check.Require(std::isfinite(min_std) && min_std > 0, "min_std", "positive and finite", min_std);
}

CemSearch::CemSearch(int obs_dim, int stim_dim, double amplitude, CemSearchSettings settings)
    : amplitude_(amplitude),
      settings_((settings.Validate(), settings)),
      objective_(obs_dim, stim_dim, settings.population) {
  if (!(amplitude > 0)) throw std::invalid_argument("CemSearch needs amplitude > 0");
  samples_.resize(settings_.population, stim_dim);
  noise_.resize(settings_.population, stim_dim);
  mean_.resize(stim_dim);
  std_.resize(stim_dim);
  order_.resize(settings_.population);
}

double CemSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2, double* stim) {
  objective_.CheckNetworks(f_hat, q1, q2);
  objective_.SetState(obs, f_hat);
  const int d = stim_dim(), elites = settings_.elites;
  const float amp = static_cast<float>(amplitude_), min_std = static_cast<float>(settings_.min_std * amplitude_);
  rng_.seed(settings_.seed);
  mean_.setZero();
  std_.setConstant(amp);
  float best = -INFINITY;
  for (int k = 0; k < d; ++k) stim[k] = 0.0;
  const nn::Vector& v = objective_.value();
  auto key = [&](int i) { return std::isnan(v[i]) ? -INFINITY : v[i]; };  // NaN never wins
  for (int it = 0; it < settings_.iterations; ++it) {
    copac::FillStandardNormal(rng_, noise_.data(), noise_.size());
    samples_ = (noise_.array().rowwise() * std_.array()).rowwise() + mean_.array();
    samples_.row(0) = mean_;  // the current mean always competes
    samples_ = samples_.cwiseMax(-amp).cwiseMin(amp);
    objective_.Evaluate(samples_, f_hat, q1, q2, /*gradient=*/false);
    std::iota(order_.begin(), order_.end(), 0);
    std::partial_sort(order_.begin(), order_.begin() + elites, order_.end(),
                      [&](int a, int b) { return key(a) > key(b); });
    if (key(order_[0]) > best) {
      best = v[order_[0]];
      for (int k = 0; k < d; ++k) stim[k] = samples_(order_[0], k);
    }
    mean_.setZero();
    for (int e = 0; e < elites; ++e) mean_ += samples_.row(order_[e]);
    mean_ /= static_cast<float>(elites);
    std_.setZero();
    for (int e = 0; e < elites; ++e) std_.array() += (samples_.row(order_[e]) - mean_).array().square();
    std_ = (std_.array() / static_cast<float>(elites)).sqrt().max(min_std);
  }
  return best;
}

}  // namespace copac
