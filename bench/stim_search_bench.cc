// Latency of one stimulation decision at the network sizes of docs/spec.md: f_hat 64-32-8 and the
// world critics, Pendulum's 32-32 twin at d = 2 (grid 100 per dimension = 10 000 candidates,
// the gradient search and CEM), and the elbow's 256-256 twin at d = 16 (the `bryan` preset, where
// no grid fits). Prints median and p99 over 1000 decisions at varying states, the heap
// allocations counted during those decisions and the mean objective reached (the same states for
// every search of a block, so the means compare). L-BFGS (Ceres) is the analysis path: it allocates.
//   build/cpp/bench/stim_search_bench
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "copac/cem_search.h"
#include "copac/gradient_search.h"
#include "copac/grid_search.h"
#include "copac/lbfgs_search.h"
#include "support/alloc_counter.h"

using namespace copac;

namespace {

struct Networks {
  nn::Mlp f_hat, q1, q2;
  Networks(int obs_dim, int stim_dim, int act_dim, int critic_width)
      : f_hat(nn::StackedMlp(obs_dim + stim_dim, {64, 32, 8}, act_dim, nn::Activation::kRelu, nn::Activation::kTanh)),
        q1(nn::StackedMlp(obs_dim + act_dim, {critic_width, critic_width}, 1, nn::Activation::kRelu,
                          nn::Activation::kIdentity)),
        q2(q1.settings()) {
    std::mt19937_64 rng(1);
    f_hat.InitUniform(rng);
    q1.InitUniform(rng);
    q2.InitUniform(rng);
  }
};

void Report(const char* name, int obs_dim, int decisions, const std::function<double(const double*)>& decide) {
  std::vector<double> obs(obs_dim, 0.1), us;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) decide(obs.data());  // sizes the workspaces
  size_t allocations = 0;
  double total = 0.0;
  for (int i = 0; i < decisions; ++i) {
    for (double& o : obs) o = uniform(rng);
    const auto start = std::chrono::steady_clock::now();
    {
      testing::AllocationCounter counter;
      total += decide(obs.data());
      allocations += counter.count();
    }
    us.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() * 1e6);
  }
  std::sort(us.begin(), us.end());
  std::printf("%-44s median %8.1f us   p99 %8.1f us   allocations/call %7.2f   mean J %.5f\n", name, us[us.size() / 2],
              us[us.size() * 99 / 100], double(allocations) / decisions, total / decisions);
}

// Report for one search's Argmax on `nets` (the states have the search's obs_dim entries).
void ReportSearch(const char* name, StimSearch& search, const Networks& nets) {
  double stim[16];
  Report(name, search.obs_dim(), 1000,
         [&](const double* obs) { return search.Argmax(obs, nets.f_hat, nets.q1, nets.q2, stim); });
}

}  // namespace

int main() {
  // Pendulum: obs 3, act 1, d = 2
  Networks pendulum(3, 2, 1, 32);
  GridSearch grid(3, 2, 100, 5.0);
  GradientSearch gradient(3, 2, 5.0, GradientSearchSettings{});
  ReportSearch("Pendulum d=2 grid 100x100", grid, pendulum);
  ReportSearch("Pendulum d=2 gradient", gradient, pendulum);
  CemSearch cem(3, 2, 5.0);
  ReportSearch("Pendulum d=2 CEM", cem, pendulum);
  LbfgsSearch lbfgs(3, 2, 5.0);
  ReportSearch("Pendulum d=2 L-BFGS (Ceres)", lbfgs, pendulum);
  // myoElbowPose1D6MRandom: obs 9, act 6 muscles, bryan preset d = 16
  Networks elbow(9, 16, 6, 256);
  GradientSearch gradient16(9, 16, 5.0, GradientSearchSettings{});
  ReportSearch("elbow d=16 gradient (256-256 critics)", gradient16, elbow);
  CemSearch cem16(9, 16, 5.0);
  ReportSearch("elbow d=16 CEM (256-256 critics)", cem16, elbow);
  LbfgsSearch lbfgs16(9, 16, 5.0);
  ReportSearch("elbow d=16 L-BFGS (Ceres, 2 starts)", lbfgs16, elbow);
  LbfgsSearchSettings four;
  four.starts = 4;
  LbfgsSearch lbfgs16_four(9, 16, 5.0, four);
  ReportSearch("elbow d=16 L-BFGS (Ceres, 4 starts)", lbfgs16_four, elbow);
  // the other searches given L-BFGS's time: more starts and steps, a larger population
  GradientSearch gradient16_long(9, 16, 5.0, GradientSearchSettings{128, 4, 40, 0.1, 0});
  ReportSearch("elbow d=16 gradient 4 starts x 40 steps", gradient16_long, elbow);
  CemSearch cem16_long(9, 16, 5.0, CemSearchSettings{256, 12, 12, 0.01, 0});
  ReportSearch("elbow d=16 CEM 256 x 12 iterations", cem16_long, elbow);
}
