// Prints the controller's decisions for a fixed set of observations, two lines each:
//   d <index> <value> <stim_0> ... <stim_{d-1}>      the decision and its objective
//   p <index> <J(c_0)> ... <J(c_3)>                  the objective at four fixed stimulations
// With --evaluate FILE (an earlier output, say another build's), prints instead, per decision,
//   e <index> <J(that decision's stimulation)>       under this build's numerics.
// The observations come from a 64-bit Mersenne Twister (std::mt19937_64 is fully specified, so
// every platform draws the same numbers), uniform in [-scale, scale]. scripts/test_cross.sh runs
// it natively and under qemu-aarch64 and compares the outputs.
//
//   controller_decisions --models DIR --task ID --f-hat FILE [--stim-dim N] [--count N] [--scale S]
//                        [--evaluate FILE]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <random>
#include <string>
#include <vector>

#include "controller/controller.h"

int main(int argc, char** argv) {
  std::string models, task, f_hat, evaluate;
  int stim_dim = 2, count = 20;
  double scale = 1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--models")
      models = argv[i + 1];
    else if (arg == "--task")
      task = argv[i + 1];
    else if (arg == "--f-hat")
      f_hat = argv[i + 1];
    else if (arg == "--stim-dim")
      stim_dim = std::atoi(argv[i + 1]);
    else if (arg == "--count")
      count = std::atoi(argv[i + 1]);
    else if (arg == "--scale")
      scale = std::atof(argv[i + 1]);
    else if (arg == "--evaluate")
      evaluate = argv[i + 1];
    else {
      std::fprintf(stderr, "controller_decisions: unknown option %s\n", arg.c_str());
      return 2;
    }
  }
  if (models.empty() || task.empty() || f_hat.empty() || count < 1) {
    std::fprintf(stderr,
                 "usage: controller_decisions --models DIR --task ID --f-hat FILE [--stim-dim N] "
                 "[--count N] [--scale S]\n");
    return 2;
  }
  copac::controller::ControllerSettings settings;
  settings.stim_dim = stim_dim;
  copac::controller::Controller controller;
  std::string error;
  const auto status = controller.Init(settings, copac::controller::WorldCriticFiles(models, task, f_hat), &error);
  if (status != copac::controller::Status::kOk) {
    std::fprintf(stderr, "controller_decisions: %s: %s\n", copac::controller::StatusName(status), error.c_str());
    return 1;
  }
  std::mt19937_64 rng(12345);
  std::vector<double> obs(controller.obs_dim()), stim(controller.stim_dim());
  std::vector<std::vector<double>> observations(count, obs);
  for (auto& o : observations) {
    for (double& v : o) v = scale * (2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0);
  }
  if (!evaluate.empty()) {
    std::ifstream in(evaluate);
    if (!in) {
      std::fprintf(stderr, "controller_decisions: cannot open '%s'\n", evaluate.c_str());
      return 1;
    }
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string kind;
      int n = -1;
      double value;
      if (!(fields >> kind >> n) || kind != "d") continue;
      if (n < 0 || n >= count || !(fields >> value)) return 1;
      for (double& s : stim) {
        if (!(fields >> s)) return 1;
      }
      float j = 0;
      controller.Objective(observations[n].data(), stim.data(), &j);
      std::printf("e %d %.9g\n", n, j);
    }
    return 0;
  }
  // four fixed stimulations: none, two corners and an inner point
  const double amp = settings.envelope.amplitude;
  std::vector<std::vector<double>> probes(4, std::vector<double>(controller.stim_dim()));
  for (int k = 0; k < controller.stim_dim(); ++k) {
    probes[1][k] = amp;
    probes[2][k] = k % 2 ? amp : -amp;
    probes[3][k] = 0.3 * amp * (k + 1) / controller.stim_dim();
  }
  for (int n = 0; n < count; ++n) {
    copac::controller::StepReport report;
    controller.ResetEpisode();  // each decision on its own: no slew or budget carried over
    if (controller.Step(observations[n].data(), stim.data(), &report) != copac::controller::Status::kOk) return 1;
    std::printf("d %d %.9g", n, report.value);
    for (double s : stim) std::printf(" %.9g", s);
    std::printf("\np %d", n);
    for (const auto& c : probes) {
      float j = 0;
      controller.Objective(observations[n].data(), c.data(), &j);
      std::printf(" %.9g", j);
    }
    std::printf("\n");
  }
  return 0;
}
