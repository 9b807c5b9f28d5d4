// Task::LoadState on an untrusted saved task state (the tail of every checkpoint). The first
// byte picks the task (every task of the registry); an accepted state must take a step.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_check.h"
#include "nn/binary_io.h"
#include "sim/registry.h"

namespace {
std::vector<std::unique_ptr<copac::sim::Task>>& Tasks() {
  static std::vector<std::unique_ptr<copac::sim::Task>> tasks = [] {
    std::vector<std::unique_ptr<copac::sim::Task>> made;
    for (const std::string& id : copac::sim::TaskIds()) {
      made.push_back(copac::sim::MakeTask(id, copac::sim::DefaultModelRoot()));
    }
    return made;
  }();
  return tasks;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  auto& tasks = Tasks();
  copac::sim::Task& task = *tasks[data[0] % tasks.size()];
  copac::sim::Vec obs(task.spec().obs_dim);
  task.Reset(0, obs);  // every input starts from the same state, so that findings reproduce
  copac::nn::BinaryReader in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1),
                             "SAC checkpoint 'fuzz.sac'");
  const bool ok = copac::fuzz::LoadOrRefuse([&] { task.LoadState(in); }, "fuzz.sac");
  if (ok) {
    const copac::sim::Vec action = copac::sim::Vec::Zero(task.spec().act_dim);
    try {
      task.Step(action, obs);
    } catch (const std::logic_error& e) {
      // a state saved after its episode ended may not step (std::logic_error: reset first)
      COPAC_FUZZ_REQUIRE(!task.episode_active(), std::string("a step of an active task refused: ") + e.what());
    }
  }
  return 0;
}
