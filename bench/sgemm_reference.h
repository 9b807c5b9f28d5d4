// What the training benchmarks measure themselves against: single-core sgemm through the same
// nn::Gemm* the networks use, the multiply-adds of one SAC update, and timers. Rates are in
// process CPU time, so other load on the machine slows the reference and the measured code alike.
#pragma once

#include <time.h>

#include <algorithm>
#include <chrono>
#include <utility>
#include <vector>

#include "nn/gemm.h"

namespace copac::bench {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// CPU seconds of this process (all its threads) since some fixed point.
inline double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// {wall seconds, process CPU seconds} of fn().
template <typename Fn>
std::pair<double, double> Time(Fn&& fn) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  fn();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return {wall, CpuSeconds() - cpu0};
}

// GFLOP/s (CPU time) of c = a b^T at m x k x n (a: m x k, b: n x k), median of 5 batches of `reps`.
inline double GemmRate(int m, int k, int n, int reps) {
  nn::Matrix a = nn::Matrix::Random(m, k), b = nn::Matrix::Random(n, k), c(m, n);
  nn::GemmTransB(a, b, c);
  std::vector<double> rates;
  for (int r = 0; r < 5; ++r) {
    const double cpu = Time([&] {
                         for (int i = 0; i < reps; ++i) nn::GemmTransB(a, b, c);
                       }).second;
    rates.push_back(2.0 * m * k * n * reps / cpu * 1e-9);
  }
  return Median(rates);
}

// FLOPs of the matrix products in one SAC update (rl::Sac::Update) with two hidden layers of
// `width`: the twin targets on (s', a'), the twin critics forward and backward (weights, and inputs
// above the first layer), forward on (s, a_pi) with their input gradients; the actor forward on s'
// and s, and its backward.
inline double SacUpdateFlops(int obs, int act, int width, int batch) {
  auto forward = [&](int in, int out) { return double(batch) * (in * width + width * width + width * out); };
  const double critic = forward(obs + act, 1), actor = forward(obs, 2 * act);
  const double first_critic = double(batch) * (obs + act) * width, first_actor = double(batch) * obs * width;
  const double macs = 2 * critic + 2 * critic + 2 * (2 * critic - first_critic) + 2 * critic + 2 * critic + 2 * actor +
                      (2 * actor - first_actor);
  return 2.0 * macs;
}

}  // namespace copac::bench
