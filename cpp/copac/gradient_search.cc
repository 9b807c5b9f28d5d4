#include "copac/gradient_search.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "rl/random.h"

namespace copac {

void GradientSearchSettings::Validate() const {
  auto fail = [](const char* field, const char* expected) {
    throw std::invalid_argument(std::string("GradientSearchSettings.") + field + " should be " + expected);
  };
  if (screen < 1) fail("screen", ">= 1");
  if (starts < 1 || starts > screen) fail("starts", "between 1 and screen");
  if (iterations < 0) fail("iterations", ">= 0");
  if (!(step > 0)) fail("step", "positive");
}

nn::Matrix ScreeningPoints(int screen, int stim_dim, double amplitude, uint64_t seed) {
  nn::Matrix points = nn::Matrix::Zero(screen, stim_dim);
  rl::Rng rng(seed);
  for (int i = 1; i < screen; ++i) {
    for (int k = 0; k < stim_dim; ++k) {
      points(i, k) = static_cast<float>(amplitude * (2.0 * rl::UniformFloat(rng) - 1.0));
    }
  }
  return points;
}

GradientSearch::GradientSearch(int obs_dim, int stim_dim, double amplitude, GradientSearchSettings settings)
    : amplitude_(amplitude),
      settings_((settings.Validate(), settings)),
      screen_(obs_dim, stim_dim, settings.screen),
      climb_(obs_dim, stim_dim, settings.starts) {
  if (!(amplitude > 0)) throw std::invalid_argument("GradientSearch needs amplitude > 0");
  // point 0 is no stimulation; the others are fixed uniform points, the same for every decision
  screen_points_ = ScreeningPoints(settings_.screen, stim_dim, amplitude, settings_.seed);
  c_.resize(settings_.starts, stim_dim);
  accepted_c_.resize(settings_.starts, stim_dim);
  accepted_grad_.resize(settings_.starts, stim_dim);
  accepted_value_.resize(settings_.starts);
  length_.resize(settings_.starts);
  order_.resize(settings_.screen);
}

double GradientSearch::Argmax(const double* obs, const nn::Mlp& f_hat, const nn::Mlp& q1, const nn::Mlp& q2,
                              double* stim) {
  screen_.CheckNetworks(f_hat, q1, q2);
  const int n = settings_.starts, d = stim_dim();
  screen_.SetState(obs);
  climb_.SetState(obs);
  screen_.Evaluate(screen_points_, f_hat, q1, q2, /*gradient=*/false);
  // the n best screening points, best first
  const nn::Vector& sv = screen_.value();
  std::iota(order_.begin(), order_.end(), 0);
  auto key = [&](int i) { return std::isnan(sv[i]) ? -INFINITY : sv[i]; };  // NaN never wins
  std::partial_sort(order_.begin(), order_.begin() + n, order_.end(), [&](int a, int b) { return key(a) > key(b); });
  for (int i = 0; i < n; ++i) c_.row(i) = screen_points_.row(order_[i]);

  const float amp = static_cast<float>(amplitude_);
  const float first_length = static_cast<float>(settings_.step * amplitude_);
  float best = sv[order_[0]];
  for (int k = 0; k < d; ++k) stim[k] = screen_points_(order_[0], k);
  length_.setConstant(first_length);
  for (int it = 0; it <= settings_.iterations; ++it) {
    climb_.Evaluate(c_, f_hat, q1, q2, /*gradient=*/true);
    const nn::Vector& v = climb_.value();
    for (int i = 0; i < n; ++i) {
      if (it == 0 || v[i] >= accepted_value_[i]) {
        // an improvement (or the start): keep it, lengthen the next step
        accepted_c_.row(i) = c_.row(i);
        accepted_grad_.row(i) = climb_.gradient().row(i);
        accepted_value_[i] = v[i];
        if (it > 0) length_[i] *= 1.2f;
        if (v[i] > best) {
          best = v[i];
          for (int k = 0; k < d; ++k) stim[k] = c_(i, k);
        }
      } else {
        length_[i] *= 0.5f;  // overshot: step again from the last accepted point, shorter
      }
    }
    if (it == settings_.iterations) break;
    for (int i = 0; i < n; ++i) {
      const float norm = accepted_grad_.row(i).norm();
      c_.row(i) = accepted_c_.row(i);
      if (norm > 0 && std::isfinite(norm)) c_.row(i) += (length_[i] / norm) * accepted_grad_.row(i);
    }
    c_ = c_.cwiseMax(-amp).cwiseMin(amp);
  }
  return best;
}

}  // namespace copac
