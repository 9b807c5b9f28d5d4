// The MBPO coprocessor baseline's cost per real step at the sizes of docs/spec.md on Pendulum (obs 3,
// stimulation 2): 40 SAC updates (512-512, batch 256), 400 model rollouts (7 x 4 x 200 SiLU
// ensemble, 5 elites, SAC's actor), and the model fits amortised over the 250 real steps between
// them; each against single-core sgemm (OpenBLAS through nn::Gemm*) measured in the same run.
// The model's data are real M-bar transitions (the packaged brain, lesion 0.5, random stimulation).
// The updates' share of the sgemm rate is measured in process CPU time, round by round with an
// sgemm reference timed just before each round, so other processes on the machine slow both
// alike instead of skewing the ratio; wall times are printed beside. A second learner with
// sac.threads = 2, restored from the first one's state, times the two-thread updates and checks
// that they leave bitwise the same networks.
//   build/<dir>/bench/mbpo_bench [real steps = 5000]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "brain/mlp_brain.h"
#include "copac/coprocessor.h"
#include "copac/mbpo_stimulation_policy.h"
#include "sgemm_reference.h"
#include "sim/registry.h"

namespace {

using copac::bench::GemmRate;
using copac::bench::Median;
using copac::bench::Time;
using copac::nn::Matrix;

}  // namespace

int main(int argc, char** argv) {
  const int budget = argc > 1 ? std::atoi(argv[1]) : 5000;  // 25 Pendulum episodes
  const int obs = 3, stim = 2;
  copac::MbpoSettings settings;  // docs/spec.md §9
  settings.real_buffer_size = budget;
  std::printf(
      "MBPO coprocessor, Pendulum (obs %d, stim %d), docs/spec.md §9 sizes: ensemble 7 x 4 x 200 SiLU (5 elites),\n"
      "  %d rollouts / step, %d SAC updates / step (512-512, batch 256), fits every %d steps\n\n",
      obs, stim, settings.rollouts_per_step, settings.updates_per_step, settings.model_train_period);

  const double peak = GemmRate(1024, 1024, 1024, 3);
  const double sac_layer = GemmRate(256, 512, 512, 300);
  const double model_layer = GemmRate(256, 200, 200, 2000);
  const double elite_layer = GemmRate(80, 200, 200, 5000);
  std::printf(
      "single-core sgemm (CPU time): 1024^3 %.1f GFLOP/s; 256x512x512 %.1f; 256x200x200 %.1f; 80x200x200 %.1f\n\n",
      peak, sac_layer, model_layer, elite_layer);

  // the model fits a run makes, every 250 real steps up to the budget, each continuing from the
  // last, on real M-bar transitions under uniformly random stimulation
  copac::MbpoStimulationPolicy policy("Pendulum-v1", obs, stim, copac::safety::EnvelopeSettings{}, settings);
  copac::MbpoModel& model = policy.model();
  const copac::nn::GaussianEnsemble& ens = model.ensemble();
  const double row_macs = ens.MacsPerRow();
  const double first_layer = double(obs + stim) * settings.model.hidden[0];
  auto fit_flops = [&](const copac::ModelFitStats& f) {
    const double train = 2.0 * (3 * row_macs - first_layer) * settings.model.members * f.train_rows;
    const double holdout = 2.0 * row_macs * settings.model.members * f.holdout_rows;
    return (train + holdout) * f.epochs + holdout;
  };
  const copac::nn::Mlp actor = copac::nn::Mlp::Load(std::string(COPAC_MODELS_DIR) + "/world/Pendulum-v1/actor.mlp");
  auto task = copac::sim::MakeTask("Pendulum-v1", "");
  auto brain = std::make_unique<copac::brain::MlpBrain>(actor, task->spec().act_low, task->spec().act_high,
                                                        copac::brain::MlpBrainSettings{0.5, 0, 2, 0});
  copac::CoprocessorMdp mdp(std::move(task), std::move(brain), copac::safety::EnvelopeSettings{});
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  copac::sim::Vec o(3), next(3), c(2), a(1), applied(2);
  mdp.Reset(0, o);
  std::printf("model fits, in CPU time (every 4th printed):\n%8s %7s %9s %10s %10s %12s\n", "rows", "epochs", "s",
              "GFLOP/s", "of 1024^3", "holdout MSE");
  double fit_seconds_total = 0.0, fit_flops_total = 0.0;
  double train_row_epochs = 0.0, holdout_row_epochs = 0.0;  // for the peer's fits (bench/mbpo_torch_peer.py)
  int fits_total = 0, epochs_total = 0;
  for (int i = 0; i < budget; ++i) {
    c << u(rng), u(rng);
    const copac::CoprocessorStep s = mdp.Step(c, next, a, applied);
    const double unit[2] = {applied[0] / 5.0, applied[1] / 5.0};
    model.Add(o.data(), unit, s.result.reward, next.data());
    o = next;
    if ((i + 1) % 200 == 0) mdp.Reset(i, o);
    if ((i + 1) % settings.model_train_period != 0) continue;
    copac::ModelFitStats f;
    const double s_fit = Time([&] { f = model.Fit(); }).second;
    fit_seconds_total += s_fit;
    fit_flops_total += fit_flops(f);
    epochs_total += f.epochs;
    train_row_epochs += double(f.train_rows) * f.epochs;
    holdout_row_epochs += double(f.holdout_rows) * (f.epochs + 1);
    if (++fits_total % 4 == 1) {
      std::printf("%8ld %7d %9.2f %10.1f %9.0f%% %12.4f\n", model.size(), f.epochs, s_fit, fit_flops(f) / s_fit * 1e-9,
                  100 * fit_flops(f) / s_fit * 1e-9 / peak, f.holdout_mse);
    }
  }
  const double fit_per_step = fit_seconds_total / budget;
  std::printf("all %d fits (%d epochs): %.1f s, %.1f GFLOP, %.1f GFLOP/s -> %.1f ms per real step over %d steps\n",
              fits_total, epochs_total, fit_seconds_total, fit_flops_total * 1e-9,
              fit_flops_total / fit_seconds_total * 1e-9, fit_per_step * 1e3, budget);

  // rollouts and updates on the fully fitted model
  for (int i = 0; i < 3; ++i) policy.Rollouts();  // fill the model buffer past a minibatch
  policy.Updates();
  const int width = settings.sac.hidden[0];
  auto rollout_flops = [&](int horizon) {
    const double actor = double(obs) * width + double(width) * width + double(width) * 2 * stim;
    return 2.0 * (actor + row_macs) * settings.rollouts_per_step * horizon;
  };
  // the two-thread learner, restored from the same state, runs the same rounds
  copac::MbpoSettings two = settings;
  two.sac.threads = 2;
  copac::MbpoStimulationPolicy policy2("Pendulum-v1", obs, stim, copac::safety::EnvelopeSettings{}, two);
  {
    copac::nn::BinaryWriter out;
    policy.SaveState(out);
    copac::nn::BinaryReader in(out.bytes(), "the one-thread learner's state");
    policy2.LoadState(in);
  }
  const double upd_flops =
      copac::bench::SacUpdateFlops(obs, stim, width, settings.sac.batch_size) * settings.updates_per_step;
  std::vector<double> t_roll, upd_wall, upd_cpu, of_peak, of_layer, upd2_wall;
  for (int r = 0; r < 7; ++r) {
    const double peak_now = GemmRate(1024, 1024, 1024, 3), layer_now = GemmRate(256, 512, 512, 100);
    t_roll.push_back(Time([&] { policy.Rollouts(); }).second);
    const auto [wall, cpu] = Time([&] { policy.Updates(); });
    upd_wall.push_back(wall);
    upd_cpu.push_back(cpu);
    of_peak.push_back(upd_flops / cpu * 1e-9 / peak_now);
    of_layer.push_back(upd_flops / cpu * 1e-9 / layer_now);
    policy2.Rollouts();
    upd2_wall.push_back(Time([&] { policy2.Updates(); }).first);
  }
  bool same = true;
  for (int c = 0; c < 2; ++c)
    same = same && policy.sac().critic(c).parameters() == policy2.sac().critic(c).parameters();
  same = same && policy.sac().actor().net().parameters() == policy2.sac().actor().net().parameters();
  const double roll = Median(t_roll), upd = Median(upd_wall), upd_c = Median(upd_cpu), upd2 = Median(upd2_wall);
  std::printf("\nper real step (median of 7 rounds, each after its own sgemm reference):\n");
  std::printf(
      "  %2d SAC updates      %8.1f ms wall, %.1f ms CPU  %6.1f GFLOP  %6.1f GFLOP/s (CPU)  "
      "%4.0f%% of 1024^3, %4.0f%% of 256x512x512 sgemm\n",
      settings.updates_per_step, upd * 1e3, upd_c * 1e3, upd_flops * 1e-9, upd_flops / upd_c * 1e-9,
      100 * Median(of_peak), 100 * Median(of_layer));
  std::printf("  the same on 2 threads %5.1f ms wall (%.2fx), networks bitwise %s\n", upd2 * 1e3, upd / upd2,
              same ? "equal" : "DIFFERENT");
  std::printf("  %3d rollouts (h=1)  %8.1f ms CPU  %6.2f GFLOP  %6.1f GFLOP/s\n", settings.rollouts_per_step,
              roll * 1e3, rollout_flops(1) * 1e-9, rollout_flops(1) / roll * 1e-9);
  std::printf("  model fits (amort.) %8.1f ms CPU  %6.2f GFLOP\n", fit_per_step * 1e3, fit_flops_total / budget * 1e-9);
  const double step = upd_c + roll + fit_per_step;  // CPU time
  const double step_flops = upd_flops + rollout_flops(1) + fit_flops_total / budget;
  std::printf("  total (one thread)  %8.1f ms CPU  %6.1f GFLOP  %6.1f GFLOP/s (%.0f%% of 1024^3 sgemm)\n", step * 1e3,
              step_flops * 1e-9, step_flops / step * 1e-9, 100 * step_flops / step * 1e-9 / peak);
  std::printf(
      "  a %d-step run (25 Pendulum episodes, horizon 1 throughout): %.0f s = %.2f h measured rate; "
      "%.0f s at the 1024^3 sgemm rate\n",
      budget, step * budget, step * budget / 3600, step_flops * budget / (peak * 1e9));

  // one line for bench/mbpo_torch_peer.py, which times the same shapes in torch
  std::printf(
      "RESULT updates_cpu_ms=%.3f updates_wall_ms=%.3f rollouts_cpu_ms=%.3f fit_cpu_ms_per_step=%.3f "
      "train_row_epochs=%.0f holdout_row_epochs=%.0f budget=%d sgemm_gflops=%.2f\n",
      upd_c * 1e3, upd * 1e3, roll * 1e3, fit_per_step * 1e3, train_row_epochs, holdout_row_epochs, budget, peak);

  // the batched ensemble: one product per member over its group, against one product over all
  // 400 rows (what a single stacked kernel could at best reach at these shapes)
  copac::nn::EnsembleWorkspace ws;
  ens.Reserve(ws, 400);
  const Matrix x = Matrix::Random(400, obs + stim);
  std::vector<int> grouped(settings.model.members + 1, 0), single(settings.model.members + 1, 400);
  single[0] = 0;
  for (int e = 0; e < settings.model.members; ++e) grouped[e + 1] = std::min(400, grouped[e] + (e < 5 ? 80 : 0));
  auto time_forward = [&](const std::vector<int>& offsets) {
    ens.Forward(x, offsets, ws);
    std::vector<double> t;
    for (int r = 0; r < 5; ++r) {
      t.push_back(Time([&] {
                    for (int i = 0; i < 200; ++i) ens.Forward(x, offsets, ws);
                  }).second /
                  200);
    }
    return Median(t);
  };
  const double t_grouped = time_forward(grouped), t_single = time_forward(single);
  const double fwd_flops = 2.0 * row_macs * 400;
  std::printf(
      "\nensemble forward of 400 rows: 5 elites x 80 rows %.1f us (%.1f GFLOP/s); "
      "1 member x 400 rows %.1f us (%.1f GFLOP/s)\n",
      t_grouped * 1e6, fwd_flops / t_grouped * 1e-9, t_single * 1e6, fwd_flops / t_single * 1e-9);
  for (int h : {5, 15}) {
    std::printf("  rollouts at horizon %2d: %.2f GFLOP per real step (%.0f ms at the h=1 rate)\n", h,
                rollout_flops(h) * 1e-9, roll * h * 1e3);
  }
  return 0;
}
