// Environment steps per second of each C++ task under uniformly random actions (resets
// included). Model files from COPAC_MODEL_ROOT or ~/.cache/copac/models.
//   build/cpp/bench/task_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "sim/registry.h"

namespace copac::sim {
namespace {

void BM_TaskStep(benchmark::State& state, const std::string& id) {
  auto task = MakeTask(id, DefaultModelRoot());
  const TaskSpec& spec = task->spec();
  Vec obs(spec.obs_dim), action(spec.act_dim);
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  uint64_t episode = 0;
  task->Reset(episode, obs);
  for (auto _ : state) {
    for (int i = 0; i < spec.act_dim; ++i) {
      action[i] = spec.act_low[i] + (spec.act_high[i] - spec.act_low[i]) * u(rng);
    }
    const StepResult r = task->Step(action, obs);
    if (r.terminated || r.truncated) task->Reset(++episode, obs);
  }
  state.SetItemsProcessed(state.iterations());
}

const bool kRegistered = [] {
  for (const std::string& id : TaskIds()) {
    benchmark::RegisterBenchmark(("BM_TaskStep/" + id).c_str(), BM_TaskStep, id);
  }
  return true;
}();

}  // namespace
}  // namespace copac::sim
