// A stimulator's firmware loop: the deployable controller (copac::controller::Controller) runs at
// a fixed rate against a sensor stream, one decision per period, and the loop reports how long
// each decision took (histogram, p50/p99/max), how many missed their period's deadline, how late
// the loop woke, how many heap allocations the decisions made and page faults the loop took, and
// the controller's static memory footprint.
//
//   firmware_loop --models models --task Pendulum-v1 --f-hat f_hat.mlp [--stim-dim 2]
//                 [--rates 130,1000] [--seconds 2] [--stream obs.csv]
//                 [--screen N] [--starts N] [--iterations N]          the search (the agent's defaults)
//                 [--realtime 1] [--mlock 0|1] [--prefault-stack KIB] [--cpu N] [--fifo PRIORITY]
//                 [--sleep absolute|relative] [--rehearse-us US]
//
// The stream is a CSV of observations (one per line, obs_dim numbers), replayed in a loop; without
// one, the loop simulates a sensor: for Pendulum-v1 the pendulum itself (Gym's equations, a weak
// periodic torque keeping it swinging), for other tasks smooth quasi-periodic signals per
// observation component. Latency is the Step call only; a deadline miss is a decision that ended
// after the end of its period; wake-up lateness is how long after its deadline the sleep returned.
// --realtime 1 does what firmware on a Linux-class core does (examples/realtime_setup.h): locks
// the memory, pre-faults 1024 KiB of stack, pins the loop to the last CPU, runs it under
// SCHED_FIFO 80 and sleeps to absolute deadlines; the other flags switch each part on or off
// (they override --realtime whatever their order), and the report says which were in effect.
// --rehearse-us US (100 with --realtime 1, else 0) wakes the loop US before each sample to run
// Controller::Rehearse at the last observation, then spins until the sample: on a core that does
// other work while the loop sleeps (a long period at 130 Hz), the networks leave the caches and a
// cold decision takes about twice a warm one. Latency is still measured from the sample.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "controller/controller.h"
#include "realtime_setup.h"
#include "support/alloc_counter.h"

namespace {

using copac::controller::Controller;
using copac::controller::ControllerSettings;
using copac::controller::Status;

using copac::firmware::ApplyRealtime;
using copac::firmware::MonotonicNs;
using copac::firmware::RealtimeSettings;
using copac::firmware::RealtimeState;

// The sensor: a recorded stream replayed, or a simulation.
class Sensor {
 public:
  Sensor(const std::string& task, int obs_dim, std::vector<double> recorded)
      : pendulum_(task == "Pendulum-v1" && obs_dim == 3), obs_dim_(obs_dim), recorded_(std::move(recorded)) {}

  // The observation at tick t (obs_dim values), advancing the simulation by one period dt.
  void Read(long t, double dt, double* obs) {
    if (!recorded_.empty()) {
      const long rows = static_cast<long>(recorded_.size()) / obs_dim_;
      std::memcpy(obs, recorded_.data() + (t % rows) * obs_dim_, sizeof(double) * obs_dim_);
      return;
    }
    if (pendulum_) {
      // Gym's Pendulum-v1 (g = 10, m = l = 1), torque 0.5 sin(0.7 s^-1 t), speed clipped at 8
      const double u = 0.5 * std::sin(0.7 * t * dt);
      theta_dot_ = std::clamp(theta_dot_ + (3.0 * 10.0 / 2.0 * std::sin(theta_) + 3.0 * u) * dt, -8.0, 8.0);
      theta_ += theta_dot_ * dt;
      obs[0] = std::cos(theta_);
      obs[1] = std::sin(theta_);
      obs[2] = theta_dot_;
      return;
    }
    for (int k = 0; k < obs_dim_; ++k) {
      obs[k] = 0.5 * std::sin((0.3 + 0.05 * k) * t * dt + 0.7 * k) + 0.2 * std::sin((2.1 + 0.13 * k) * t * dt);
    }
  }

 private:
  bool pendulum_;
  int obs_dim_;
  std::vector<double> recorded_;
  double theta_ = 2.5, theta_dot_ = 0.0;
};

bool ReadStream(const std::string& path, int obs_dim, std::vector<double>* out, std::string* error) {
  std::ifstream file(path);
  if (!file) {
    *error = "cannot open stream '" + path + "'";
    return false;
  }
  std::string line;
  long row = 0;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream values(line);
    double v;
    int n = 0;
    while (values >> v) {
      out->push_back(v);
      ++n;
    }
    if (n != obs_dim) {
      *error = "stream '" + path + "' row " + std::to_string(row) + ": " + std::to_string(n) +
               " values, the critics need obs_dim " + std::to_string(obs_dim);
      return false;
    }
    ++row;
  }
  if (row == 0) {
    *error = "stream '" + path + "' has no rows";
    return false;
  }
  return true;
}

struct RunResult {
  std::vector<long long> latency_ns;  // each Step call
  std::vector<long long> late_ns;     // each wake-up after its deadline
  long misses = 0;                    // decisions that ended after their period (wake-up late or slow)
  long over_period = 0;               // decisions that by themselves took longer than a period
  size_t allocations = 0;
  long not_ok = 0;
  long minor_faults = 0, major_faults = 0;                // page faults during the loop
  long voluntary_switches = 0, involuntary_switches = 0;  // the sleeps; preemptions
  double load[3] = {0, 0, 0};                             // the load average when it started
};

RunResult RunAtRate(Controller& controller, Sensor& sensor, double hz, double seconds, bool absolute_sleep,
                    long long rehearse_ns) {
  const long steps = std::max(1L, std::lround(hz * seconds));
  const long long period = std::llround(1e9 / hz);
  RunResult result;
  // sized before the loop: the loop itself allocates nothing
  result.latency_ns.assign(steps, 0);
  result.late_ns.assign(steps, 0);
  std::vector<double> obs(controller.obs_dim()), stim(controller.stim_dim());
  controller.ResetEpisode();
  if (getloadavg(result.load, 3) != 3) result.load[0] = result.load[1] = result.load[2] = -1;
  rusage before{}, after{};
  MonotonicNs();  // the first clock read faults in the vDSO's data page, which mlockall leaves out
  getrusage(RUSAGE_SELF, &before);
  long long deadline = MonotonicNs() + period;
  {
    copac::testing::AllocationCounter allocations;
    for (long t = 0; t < steps; ++t) {
      sensor.Read(t, 1.0 / hz, obs.data());
      const long long start = MonotonicNs();
      if (controller.Step(obs.data(), stim.data()) != Status::kOk) ++result.not_ok;
      const long long end = MonotonicNs();
      result.latency_ns[t] = end - start;
      if (end > deadline) ++result.misses;
      if (end - start > period) ++result.over_period;
      // the stimulator applies stim at the period's end; the next period starts then
      if (rehearse_ns > 0 && rehearse_ns < period) {
        // wake early, bring the networks back into the caches, then spin to the sample: sleeping
        // again would let other work on this core evict them
        copac::firmware::SleepUntil(deadline - rehearse_ns, absolute_sleep);
        controller.Rehearse(obs.data());
        while (MonotonicNs() < deadline) {
        }
      }
      copac::firmware::SleepUntil(deadline, absolute_sleep);
      result.late_ns[t] = std::max(0LL, MonotonicNs() - deadline);
      deadline += period;
    }
    result.allocations = allocations.count();
  }
  getrusage(RUSAGE_SELF, &after);
  result.minor_faults = after.ru_minflt - before.ru_minflt;
  result.major_faults = after.ru_majflt - before.ru_majflt;
  result.voluntary_switches = after.ru_nvcsw - before.ru_nvcsw;
  result.involuntary_switches = after.ru_nivcsw - before.ru_nivcsw;
  return result;
}

// The p-th quantile (0 < p <= 1) of sorted values, in microseconds.
double QuantileUs(const std::vector<long long>& sorted, double p) {
  const size_t n = sorted.size();
  return sorted[std::min(n - 1, static_cast<size_t>(std::ceil(p * n)) - 1)] / 1e3;
}

void Report(double hz, const RunResult& r, const RealtimeState& realtime, int rehearse_us) {
  std::vector<long long> sorted = r.latency_ns, late = r.late_ns;
  std::sort(sorted.begin(), sorted.end());
  std::sort(late.begin(), late.end());
  const size_t n = sorted.size();
  std::printf(
      "  %g Hz: %zu decisions, period %.1f us: p50 %.1f us, p99 %.1f us, max %.1f us; "
      "%ld deadline misses (%ld decisions longer than a period); %zu allocations; %ld non-ok statuses\n",
      hz, n, 1e6 / hz, QuantileUs(sorted, 0.5), QuantileUs(sorted, 0.99), sorted.back() / 1e3, r.misses, r.over_period,
      r.allocations, r.not_ok);
  std::printf(
      "    wake-up lateness p50 %.1f us, p99 %.1f us, max %.1f us; page faults in the loop: %ld minor, "
      "%ld major; context switches: %ld voluntary, %ld involuntary\n",
      QuantileUs(late, 0.5), QuantileUs(late, 0.99), late.back() / 1e3, r.minor_faults, r.major_faults,
      r.voluntary_switches, r.involuntary_switches);
  std::printf(
      "    load average at the start (1/5/15 min): %.2f %.2f %.2f; realtime: %s; rehearsal %d us before "
      "each sample%s\n",
      r.load[0], r.load[1], r.load[2], realtime.Describe().c_str(), rehearse_us,
      rehearse_us * 1000.0 >= 1e9 / hz ? " (longer than the period: off)" : "");
  // a histogram in microseconds, bins doubling in width
  const double edges[] = {0, 10, 20, 30, 40, 50, 75, 100, 150, 200, 300, 500, 1000, 2000, 5000, 1e9};
  const int bins = sizeof edges / sizeof edges[0] - 1;
  std::vector<long> counts(bins, 0);
  for (long long ns : sorted) {
    const double us = ns / 1e3;
    for (int b = 0; b < bins; ++b) {
      if (us < edges[b + 1]) {
        ++counts[b];
        break;
      }
    }
  }
  for (int b = 0; b < bins; ++b) {
    if (counts[b] == 0) continue;
    const int bar = static_cast<int>(std::lround(50.0 * counts[b] / n));
    char label[32];
    if (edges[b + 1] >= 1e9) {
      std::snprintf(label, sizeof label, ">= %g us", edges[b]);
    } else {
      std::snprintf(label, sizeof label, "%g-%g us", edges[b], edges[b + 1]);
    }
    std::printf("    %-14s %7ld %s\n", label, counts[b], std::string(bar, '#').c_str());
  }
}

int Usage(const char* message) {
  std::fprintf(stderr,
               "firmware_loop: %s\nusage: firmware_loop --models DIR --task ID --f-hat FILE "
               "[--stim-dim N] [--rates HZ,HZ] [--seconds S] [--stream CSV]\n"
               "       [--screen N] [--starts N] [--iterations N]  (the search; defaults are the agent's)\n"
               "       [--realtime 0|1] [--mlock 0|1] [--prefault-stack KIB] [--cpu N (-1 = any)]\n"
               "       [--fifo PRIORITY (0 = off)] [--sleep absolute|relative] [--rehearse-us US]\n",
               message);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string models, task, f_hat, stream, rates = "130,1000", sleep = "absolute";
  int stim_dim = 2;
  double seconds = 2.0;
  bool realtime = false;
  // each part of the real-time setup, when given: it overrides --realtime's choice
  std::optional<int> mlock, prefault_kib, cpu, fifo, rehearse_us;
  ControllerSettings settings;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return Usage(("missing value for " + arg).c_str());
    const char* value = argv[++i];
    if (arg == "--models")
      models = value;
    else if (arg == "--task")
      task = value;
    else if (arg == "--f-hat")
      f_hat = value;
    else if (arg == "--stream")
      stream = value;
    else if (arg == "--rates")
      rates = value;
    else if (arg == "--stim-dim")
      stim_dim = std::atoi(value);
    else if (arg == "--seconds")
      seconds = std::atof(value);
    else if (arg == "--realtime")
      realtime = std::atoi(value) != 0;
    else if (arg == "--mlock")
      mlock = std::atoi(value);
    else if (arg == "--prefault-stack")
      prefault_kib = std::atoi(value);
    else if (arg == "--cpu")
      cpu = std::atoi(value);
    else if (arg == "--fifo")
      fifo = std::atoi(value);
    else if (arg == "--sleep")
      sleep = value;
    else if (arg == "--rehearse-us")
      rehearse_us = std::atoi(value);
    else if (arg == "--screen")
      settings.search.screen = std::atoi(value);
    else if (arg == "--starts")
      settings.search.starts = std::atoi(value);
    else if (arg == "--iterations")
      settings.search.iterations = std::atoi(value);
    else
      return Usage(("unknown option " + arg).c_str());
  }
  if (models.empty() || task.empty() || f_hat.empty()) return Usage("--models, --task and --f-hat are required");
  if (!(seconds > 0 && seconds <= 600)) return Usage("--seconds should be in (0, 600]");
  if (sleep != "absolute" && sleep != "relative") return Usage("--sleep should be absolute or relative");
  if (prefault_kib && (*prefault_kib < 0 || *prefault_kib > 1 << 20)) {
    return Usage("--prefault-stack should be in [0, 1048576] KiB");
  }
  if (rehearse_us && (*rehearse_us < 0 || *rehearse_us > 1000000)) {
    return Usage("--rehearse-us should be in [0, 1000000] us");
  }
  if (fifo && (*fifo < 0 || *fifo > 99)) return Usage("--fifo should be a priority in [1, 99], or 0 for off");
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu && (*cpu < -1 || *cpu >= cpus)) {
    return Usage(("--cpu should be -1 (any) or in [0, " + std::to_string(cpus - 1) + "]").c_str());
  }
  RealtimeSettings rt;
  rt.lock_memory = mlock.value_or(realtime) != 0;
  rt.prefault_stack = static_cast<size_t>(prefault_kib.value_or(realtime ? 1024 : 0)) * 1024;
  rt.cpu = cpu.value_or(realtime ? static_cast<int>(cpus) - 1 : -1);
  rt.fifo_priority = fifo.value_or(realtime ? 80 : 0);
  rt.absolute_sleep = sleep == "absolute";
  const int rehearse = rehearse_us.value_or(realtime ? 100 : 0);

  settings.stim_dim = stim_dim;
  Controller controller;
  std::string error;
  const Status status = controller.Init(settings, copac::controller::WorldCriticFiles(models, task, f_hat), &error);
  if (status != Status::kOk) {
    std::fprintf(stderr, "firmware_loop: %s: %s\n", copac::controller::StatusName(status), error.c_str());
    return 1;
  }
  std::vector<double> recorded;
  if (!stream.empty() && !ReadStream(stream, controller.obs_dim(), &recorded, &error)) {
    std::fprintf(stderr, "firmware_loop: %s\n", error.c_str());
    return 1;
  }
  Sensor sensor(task, controller.obs_dim(), std::move(recorded));
  std::printf("%s: obs_dim %d, stim_dim %d, act_dim %d; gradient search %d screening points, %d starts x %d steps\n",
              task.c_str(), controller.obs_dim(), controller.stim_dim(), controller.act_dim(), settings.search.screen,
              settings.search.starts, settings.search.iterations);
  std::printf("  sensor: %s\n", stream.empty() ? "simulated" : ("recorded " + stream).c_str());
  std::printf("  static footprint: %zu bytes of parameters + %zu bytes of buffers = %zu bytes\n",
              controller.parameter_bytes(), controller.buffer_bytes(),
              controller.parameter_bytes() + controller.buffer_bytes());
  // after Init, whose allocations mlockall's MCL_CURRENT then locks
  const RealtimeState state = ApplyRealtime(rt);
  for (const std::string& warning : state.warnings)
    std::fprintf(stderr, "firmware_loop: warning: %s\n", warning.c_str());
  std::printf("  realtime: %s\n", state.Describe().c_str());
  std::stringstream list(rates);
  std::string item;
  while (std::getline(list, item, ',')) {
    const double hz = std::atof(item.c_str());
    if (!(hz > 0 && hz <= 100000)) return Usage("--rates should list rates in (0, 100000] Hz");
    const RunResult result = RunAtRate(controller, sensor, hz, seconds, rt.absolute_sleep, rehearse * 1000LL);
    Report(hz, result, state, rehearse);
  }
  return 0;
}
