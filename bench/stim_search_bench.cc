// Latency of one stimulation decision: the grid (100 per dimension, 10 000 candidates at d = 2)
// and the multi-start gradient search, with f_hat 64-32-8 and twin 64-64 critics (Pendulum's
// sizes). Prints median and p99 over 300 decisions at varying states.
//   build/cpp/bench/stim_search_bench
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "copac/gradient_search.h"
#include "copac/grid_search.h"

using namespace copac;

namespace {

void Report(const char* name, const std::function<void(const double*)>& decide) {
  std::vector<double> us;
  double obs[3] = {0.1, 0.2, 0.3};
  for (int i = 0; i < 330; ++i) {
    obs[0] = -1.0 + 0.006 * i;
    const auto start = std::chrono::steady_clock::now();
    decide(obs);
    if (i >= 30) us.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() * 1e6);
  }
  std::sort(us.begin(), us.end());
  std::printf("%-34s median %8.1f us   p99 %8.1f us\n", name, us[us.size() / 2], us[us.size() * 99 / 100]);
}

}  // namespace

int main() {
  nn::Mlp f_hat(nn::StackedMlp(5, {64, 32, 8}, 1, nn::Activation::kRelu, nn::Activation::kTanh));
  nn::Mlp q1(nn::MlpSettings{{4, 64, 64, 1}}), q2(nn::MlpSettings{{4, 64, 64, 1}});
  std::mt19937_64 rng(1);
  f_hat.InitUniform(rng);
  q1.InitUniform(rng);
  q2.InitUniform(rng);
  double stim[2];
  GridSearch grid(3, 2, 100, 5.0);
  GradientSearch gradient(3, 2, 5.0, GradientSearchSettings{});
  Report("grid 100x100", [&](const double* obs) { grid.Argmax(obs, f_hat, q1, q2, stim); });
  Report("gradient 16 starts x 40 steps", [&](const double* obs) { gradient.Argmax(obs, f_hat, q1, q2, stim); });
}
