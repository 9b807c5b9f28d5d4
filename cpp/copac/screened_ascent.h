// The pure part of the gradient stimulation search (copac/gradient_search.h): the screening
// points and the screened multi-start projected ascent, written once over any objective so that
// the training-side search (nn::Mlp networks) and the deployable controller (cpp/controller,
// fixed-size networks) run the same algorithm. Header-only, Eigen only: no MuJoCo, no BLAS, no
// exceptions, and no allocation once the scratch is sized.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "base/random.h"  // its inline draws only: the controller links no random.cc
#include "nn/types.h"

namespace copac {

// The fixed parts of one search: how many screening points, how many of them climb, how far.
struct ScreenedAscentShape {
  int screen = 128;     // screening points, c = 0 among them
  int starts = 2;       // the best screening points that climb
  int iterations = 10;  // ascent steps per start
  double step = 0.1;    // first step length, as a fraction of the box's half-width
};

// points (screen x stim_dim): row 0 is no stimulation; the others are uniform in the box from a
// engine seeded with `seed` (copac::Rng, UniformFloat), so every
// build places them identically.
inline void FillScreenPoints(uint64_t seed, double amplitude, nn::Matrix& points) {
  points.setZero();
  Rng rng(seed);
  for (Eigen::Index i = 1; i < points.rows(); ++i) {
    for (Eigen::Index k = 0; k < points.cols(); ++k) {
      points(i, k) = static_cast<float>(amplitude * (2.0 * UniformFloat(rng) - 1.0));
    }
  }
}

// The ascent's working memory, sized once for a shape and a stimulation dimension.
struct ScreenedAscentScratch {
  nn::Matrix c, accepted_c, accepted_grad;  // starts x stim_dim
  nn::Vector accepted_value, length;        // starts
  std::vector<int> order;                   // screen: screening points by value

  void Resize(const ScreenedAscentShape& shape, int stim_dim) {
    c.resize(shape.starts, stim_dim);
    accepted_c.resize(shape.starts, stim_dim);
    accepted_grad.resize(shape.starts, stim_dim);
    accepted_value.resize(shape.starts);
    length.resize(shape.starts);
    order.resize(shape.screen);
  }
  size_t bytes() const {
    return sizeof(float) *
               (c.size() + accepted_c.size() + accepted_grad.size() + accepted_value.size() + length.size()) +
           sizeof(int) * order.size();
  }
};

// Screens `points` with `screen` (rows = shape.screen), then lets the best shape.starts climb
// with `climb` (rows = shape.starts). An objective has
//   void Evaluate(const nn::Matrix& c, bool gradient);   // at the state already set
//   const nn::Vector& value() const;  const nn::Matrix& gradient() const;
// Writes the best stimulation seen to stim (stim_dim entries, inside the box) and returns its
// objective. Each start's step grows by 1.2 after an improving step and halves (from the last
// accepted point) after a worsening one; NaN values never win.
template <class Objective>
float ScreenedAscent(const ScreenedAscentShape& shape, double amplitude, const nn::Matrix& points, Objective& screen,
                     Objective& climb, ScreenedAscentScratch& s, double* stim) {
  const int n = shape.starts;
  const int d = static_cast<int>(points.cols());
  screen.Evaluate(points, /*gradient=*/false);
  // the n best screening points, best first
  const nn::Vector& sv = screen.value();
  std::iota(s.order.begin(), s.order.end(), 0);
  auto key = [&](int i) { return std::isnan(sv[i]) ? -INFINITY : sv[i]; };
  std::partial_sort(s.order.begin(), s.order.begin() + n, s.order.end(), [&](int a, int b) { return key(a) > key(b); });
  for (int i = 0; i < n; ++i) s.c.row(i) = points.row(s.order[i]);

  const float amp = static_cast<float>(amplitude);
  const float first_length = static_cast<float>(shape.step * amplitude);
  float best = sv[s.order[0]];
  for (int k = 0; k < d; ++k) stim[k] = points(s.order[0], k);
  s.length.setConstant(first_length);
  for (int it = 0; it <= shape.iterations; ++it) {
    // the last evaluation only scores the last steps: no step follows, so no gradient is needed
    const bool last = it == shape.iterations;
    climb.Evaluate(s.c, /*gradient=*/!last);
    const nn::Vector& v = climb.value();
    for (int i = 0; i < n; ++i) {
      if (it == 0 || v[i] >= s.accepted_value[i]) {
        // an improvement (or the start): keep it, lengthen the next step
        s.accepted_c.row(i) = s.c.row(i);
        if (!last) s.accepted_grad.row(i) = climb.gradient().row(i);
        s.accepted_value[i] = v[i];
        if (it > 0) s.length[i] *= 1.2f;
        if (v[i] > best) {
          best = v[i];
          for (int k = 0; k < d; ++k) stim[k] = s.c(i, k);
        }
      } else {
        s.length[i] *= 0.5f;  // overshot: step again from the last accepted point, shorter
      }
    }
    if (last) break;
    for (int i = 0; i < n; ++i) {
      const float norm = s.accepted_grad.row(i).norm();
      s.c.row(i) = s.accepted_c.row(i);
      if (norm > 0 && std::isfinite(norm)) s.c.row(i) += (s.length[i] / norm) * s.accepted_grad.row(i);
    }
    s.c = s.c.cwiseMax(-amp).cwiseMin(amp);
  }
  return best;
}

}  // namespace copac
