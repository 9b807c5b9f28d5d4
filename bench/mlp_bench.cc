// MLP forward and forward+backward at the sizes of docs/spec.md: widths 32, 64, 256 (two hidden layers),
// batches 1, 64, 256; input 12 (a critic's obs + action), output 1.
//   build/cpp/bench/mlp_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "nn/mlp.h"

namespace copac::nn {
namespace {

constexpr int kInput = 12;

Mlp MakeNet(int width) {
  Mlp mlp(MlpSettings{{kInput, width, width, 1}});
  std::mt19937_64 rng(0);
  mlp.InitUniform(rng);
  return mlp;
}

void BM_Forward(benchmark::State& state) {
  const int width = state.range(0), batch = state.range(1);
  Mlp mlp = MakeNet(width);
  const Matrix x = Matrix::Random(batch, kInput);
  for (auto _ : state) benchmark::DoNotOptimize(mlp.Forward(x).data());
  state.SetItemsProcessed(state.iterations() * batch);
}

void BM_ForwardBackward(benchmark::State& state) {
  const int width = state.range(0), batch = state.range(1);
  Mlp mlp = MakeNet(width);
  const Matrix x = Matrix::Random(batch, kInput), g = Matrix::Ones(batch, 1);
  for (auto _ : state) {
    mlp.Forward(x);
    benchmark::DoNotOptimize(mlp.Backward(g).data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
  // multiply-adds of one forward (2 flops each); backward costs about twice a forward
  const double macs = batch * (kInput * width + width * width + width);
  state.counters["GFLOP/s"] =
      benchmark::Counter(6.0 * macs * state.iterations(), benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int width : {32, 64, 256}) {
    for (int batch : {1, 64, 256}) b->Args({width, batch});
  }
  b->ArgNames({"width", "batch"});
}

BENCHMARK(BM_Forward)->Apply(Sizes);
BENCHMARK(BM_ForwardBackward)->Apply(Sizes);

}  // namespace
}  // namespace copac::nn
