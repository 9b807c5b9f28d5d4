// The deployable controller's Step back to back (warm caches, no sleeping between decisions), on
// the packaged f-hats and world critics: the compute cost alone, without the scheduling and
// cache effects a fixed-rate loop adds (examples/firmware_loop.cc measures those). Prints min,
// median and p99 over the decisions, and the mean searched objective, which a change that keeps
// the results within float tolerance leaves equal in its printed digits.
//   build/cpp/bench/controller_step_bench [decisions (default 5000)] [all|full|reduced|hand]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "controller/controller.h"

using namespace copac::controller;
using copac::ScreenedAscentShape;

namespace {

void Run(const std::string& task, double scale, ScreenedAscentShape search, int decisions) {
  ControllerSettings settings;
  settings.search = search;
  Controller controller;
  std::string error;
  const std::string models = COPAC_MODELS_DIR;
  if (controller.Init(settings, WorldCriticFiles(models, task, models + "/f_hat/" + task + ".mlp"), &error) !=
      Status::kOk) {
    std::fprintf(stderr, "controller_step_bench: %s\n", error.c_str());
    std::exit(1);
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<std::vector<double>> observations(decisions, std::vector<double>(controller.obs_dim()));
  for (auto& o : observations) {
    for (double& v : o) v = u(rng);
  }
  std::vector<double> stim(controller.stim_dim());
  std::vector<double> us(decisions);
  double total = 0;
  StepReport report;
  for (int i = 0; i < std::min(decisions, 50); ++i) controller.Step(observations[i].data(), stim.data());
  for (int i = 0; i < decisions; ++i) {
    controller.ResetEpisode();  // no slew or budget state: every decision is the search's own
    const auto start = std::chrono::steady_clock::now();
    controller.Step(observations[i].data(), stim.data(), &report);
    us[i] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    total += report.value;
  }
  std::sort(us.begin(), us.end());
  std::printf("%-22s screen %3d, %d x %2d: min %7.1f  median %7.1f  p99 %7.1f us   mean J %.4f\n", task.c_str(),
              search.screen, search.starts, search.iterations, us.front(), us[decisions / 2], us[decisions * 99 / 100],
              total / decisions);
}

}  // namespace

int main(int argc, char** argv) {
  const int decisions = argc > 1 ? std::max(100, std::atoi(argv[1])) : 5000;
  const std::string only = argc > 2 ? argv[2] : "all";
  const ScreenedAscentShape full, reduced{32, 2, 5, 0.1}, smallest{32, 1, 5, 0.1};
  if (only == "all" || only == "full") Run("Pendulum-v1", 1.0, full, decisions);
  if (only == "all" || only == "reduced") {
    Run("Pendulum-v1", 1.0, reduced, decisions);
    Run("Pendulum-v1", 1.0, smallest, decisions);
  }
  if (only == "all" || only == "hand") Run("myoHandReachFixed-v0", 0.5, full, std::max(100, decisions / 10));
}
