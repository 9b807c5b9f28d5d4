// SAC's gradient step against the machine's single-core GEMM rate, measured in the same run.
// Prints, for each (hidden width, batch): time per update, the update's GFLOP/s (its matrix
// products counted analytically) and that rate as a fraction of sgemm's at 1024^3 and at the
// update's own layer shape (batch x width x width). Then the same updates on two threads
// (SacSettings::threads = 2), with the speed-up over one thread measured alongside.
//   build/cpp/bench/sac_update_bench
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "nn/gemm.h"
#include "rl/sac.h"

namespace {

using copac::nn::Matrix;
using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// GFLOP/s of c = a b^T at m x k x n, median of 5 timed batches of `reps` products.
double GemmRate(int m, int k, int n, int reps) {
  Matrix a = Matrix::Random(m, k), b = Matrix::Random(n, k), c(m, n);
  copac::nn::GemmTransB(a, b, c);
  std::vector<double> rates;
  for (int r = 0; r < 5; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < reps; ++i) copac::nn::GemmTransB(a, b, c);
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    rates.push_back(2.0 * m * k * n * reps / s * 1e-9);
  }
  return Median(rates);
}

// multiply-adds of the products in one update (see Sac::Update): twin critics forward on
// (s', a'), (s, a) and (s, a_pi), their backward for the loss (weights, and inputs below the
// first layer) and input gradients for the actor loss; the actor forward twice and backward.
double UpdateFlops(int obs, int act, int width, int batch) {
  auto forward = [&](int in, int out) { return double(batch) * (in * width + width * width + width * out); };
  const double critic = forward(obs + act, 1), actor = forward(obs, 2 * act);
  const double first_critic = double(batch) * (obs + act) * width, first_actor = double(batch) * obs * width;
  const double macs = 2 * critic + 2 * (critic + 2 * critic - first_critic) + 2 * (critic + critic) +
                      2 * actor + (2 * actor - first_actor);
  return 2.0 * macs;
}

}  // namespace

// Median seconds per update of a learner with Pendulum's or the hand's dimensions.
double UpdateSeconds(int obs, int act, int width, int batch, int threads) {
  copac::rl::SacSettings s;
  s.hidden = {width, width};
  s.batch_size = batch;
  s.buffer_size = 10000;
  s.threads = threads;
  copac::rl::Sac sac(obs, act, s);
  std::vector<double> o(obs, 0.1), a(act);
  for (int i = 0; i < 5000; ++i) {
    o[0] = 0.001 * i;
    sac.RandomAction(a.data());
    sac.Observe(o.data(), a.data(), -1.0, o.data(), false);
  }
  const int reps = width == 64 ? 2000 : 200;
  for (int i = 0; i < reps / 10; ++i) sac.Update();
  std::vector<double> times;
  for (int r = 0; r < 5; ++r) {
    const auto start = Clock::now();
    for (int i = 0; i < reps; ++i) sac.Update();
    times.push_back(std::chrono::duration<double>(Clock::now() - start).count() / reps);
  }
  return Median(times);
}

int main() {
  const double peak = GemmRate(1024, 1024, 1024, 3);
  std::printf("sgemm 1024^3 single core: %.1f GFLOP/s\n", peak);
  std::printf("%6s %6s %12s %10s %10s %14s %12s\n", "width", "batch", "us/update", "GFLOP/s", "of 1024^3",
              "layer sgemm", "of layer");
  const int obs = 3, act = 1;  // Pendulum
  for (auto [width, batch] : {std::pair{64, 100}, std::pair{256, 256}}) {
    const double t = UpdateSeconds(obs, act, width, batch, 1);
    const double rate = UpdateFlops(obs, act, width, batch) / t * 1e-9;
    const double layer = GemmRate(batch, width, width, width == 64 ? 20000 : 2000);
    std::printf("%6d %6d %12.1f %10.1f %9.0f%% %14.1f %11.0f%%\n", width, batch, t * 1e6, rate,
                100 * rate / peak, layer, 100 * rate / layer);
  }
  std::printf("\ntwo threads (twin critics in parallel), same learner shapes\n");
  std::printf("%-22s %6s %6s %12s %12s %8s\n", "dimensions", "width", "batch", "1 thread us", "2 threads us",
              "speed-up");
  struct Shape {
    const char* name;
    int obs, act, width, batch;
  };
  for (const Shape& shape : {Shape{"Pendulum 3 / 1", 3, 1, 64, 100}, Shape{"Pendulum 3 / 1", 3, 1, 256, 256},
                             Shape{"myoHandReach 115 / 39", 115, 39, 256, 256}}) {
    const double one = UpdateSeconds(shape.obs, shape.act, shape.width, shape.batch, 1);
    const double two = UpdateSeconds(shape.obs, shape.act, shape.width, shape.batch, 2);
    std::printf("%-22s %6d %6d %12.1f %12.1f %7.2fx\n", shape.name, shape.width, shape.batch, one * 1e6,
                two * 1e6, one / two);
  }
}
