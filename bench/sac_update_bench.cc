// SAC's gradient step against the machine's single-core GEMM rate, measured in the same run.
// Prints, for each (hidden width, batch): time per update, the update's GFLOP/s (its matrix
// products counted analytically) and that rate as a fraction of sgemm's at 1024^3 and at the
// update's own layer shape (batch x width x width), in CPU time. Then the same updates on two threads
// (SacSettings::threads = 2), with the speed-up over one thread measured alongside.
//   build/cpp/bench/sac_update_bench
#include <cstdio>
#include <utility>
#include <vector>

#include "sgemm_reference.h"
#include "rl/sac.h"

namespace {

using copac::bench::GemmRate;
using copac::bench::Median;
using copac::bench::Time;

}  // namespace

// Median {wall, CPU} seconds per update of a learner with Pendulum's or the hand's dimensions. CPU
// time compares with the sgemm rate; wall time shows what a second thread buys.
std::pair<double, double> UpdateSeconds(int obs, int act, int width, int batch, int threads) {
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
  std::vector<double> walls, cpus;
  for (int r = 0; r < 5; ++r) {
    const auto [wall, cpu] = Time([&] {
      for (int i = 0; i < reps; ++i) sac.Update();
    });
    walls.push_back(wall / reps);
    cpus.push_back(cpu / reps);
  }
  return {Median(walls), Median(cpus)};
}

int main() {
  const double peak = GemmRate(1024, 1024, 1024, 3);
  std::printf("sgemm 1024^3 single core: %.1f GFLOP/s (CPU time)\n", peak);
  std::printf("%6s %6s %12s %10s %10s %14s %12s\n", "width", "batch", "us/update", "GFLOP/s", "of 1024^3",
              "layer sgemm", "of layer");
  const int obs = 3, act = 1;  // Pendulum
  for (auto [width, batch] : {std::pair{64, 100}, std::pair{256, 256}}) {
    const double t = UpdateSeconds(obs, act, width, batch, 1).second;
    const double rate = copac::bench::SacUpdateFlops(obs, act, width, batch) / t * 1e-9;
    const double layer = GemmRate(batch, width, width, width == 64 ? 20000 : 2000);
    std::printf("%6d %6d %12.1f %10.1f %9.0f%% %14.1f %11.0f%%\n", width, batch, t * 1e6, rate, 100 * rate / peak,
                layer, 100 * rate / layer);
  }
  std::printf("\ntwo threads (twin critics in parallel), same learner shapes, wall time\n");
  std::printf("%-22s %6s %6s %12s %12s %8s\n", "dimensions", "width", "batch", "1 thread us", "2 threads us",
              "speed-up");
  struct Shape {
    const char* name;
    int obs, act, width, batch;
  };
  for (const Shape& shape : {Shape{"Pendulum 3 / 1", 3, 1, 64, 100}, Shape{"Pendulum 3 / 1", 3, 1, 256, 256},
                             Shape{"myoHandReach 115 / 39", 115, 39, 256, 256}}) {
    const double one = UpdateSeconds(shape.obs, shape.act, shape.width, shape.batch, 1).first;
    const double two = UpdateSeconds(shape.obs, shape.act, shape.width, shape.batch, 2).first;
    std::printf("%-22s %6d %6d %12.1f %12.1f %7.2fx\n", shape.name, shape.width, shape.batch, one * 1e6, two * 1e6,
                one / two);
  }
}
