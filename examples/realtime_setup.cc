#include "realtime_setup.h"

#include <alloca.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace copac::firmware {
namespace {

constexpr size_t kPage = 4096;
// what the stack limit must leave for the frames above and below the pre-faulting one
constexpr size_t kStackMargin = 256 * 1024;

// Writes one byte per page of `bytes` of fresh stack below this frame. Not inlined, and through a
// volatile pointer, so the compiler keeps the writes.
__attribute__((noinline)) void TouchStack(size_t bytes) {
  volatile unsigned char* p = static_cast<unsigned char*>(alloca(bytes));
  for (size_t i = 0; i < bytes; i += kPage) p[i] = 0;
  p[bytes - 1] = 0;
}

std::string Why() { return std::strerror(errno); }

}  // namespace

std::string RealtimeState::Describe() const {
  std::string s = memory_locked ? "mlockall on" : "mlockall off";
  s += stack_prefaulted ? ", stack pre-faulted " + std::to_string(stack_prefaulted / 1024) + " KiB"
                        : ", stack not pre-faulted";
  s += cpu >= 0 ? ", CPU " + std::to_string(cpu) : ", any CPU";
  s += fifo_priority > 0 ? ", SCHED_FIFO " + std::to_string(fifo_priority) : ", normal scheduler (SCHED_OTHER)";
  s += absolute_sleep ? ", absolute sleep (clock_nanosleep TIMER_ABSTIME)" : ", relative sleep";
  return s;
}

RealtimeState ApplyRealtime(const RealtimeSettings& settings) {
  RealtimeState state;
  state.absolute_sleep = settings.absolute_sleep;
  if (settings.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      state.memory_locked = true;
    } else {
      state.warnings.push_back("mlockall failed (" + Why() + "): memory not locked");
    }
  }
  if (settings.prefault_stack > 0) {
    size_t bytes = settings.prefault_stack;
    rlimit limit{};
    if (getrlimit(RLIMIT_STACK, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
        bytes + kStackMargin > limit.rlim_cur) {
      bytes = limit.rlim_cur > 2 * kStackMargin ? limit.rlim_cur - kStackMargin : 0;
      state.warnings.push_back("stack limit " + std::to_string(limit.rlim_cur / 1024) + " KiB: pre-faulting " +
                               std::to_string(bytes / 1024) + " KiB");
    }
    if (bytes > 0) TouchStack(bytes);
    state.stack_prefaulted = bytes;
  }
  if (settings.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (settings.cpu < CPU_SETSIZE) CPU_SET(settings.cpu, &set);
    if (settings.cpu < CPU_SETSIZE && sched_setaffinity(0, sizeof set, &set) == 0) {
      state.cpu = settings.cpu;
    } else {
      state.warnings.push_back("cannot pin to CPU " + std::to_string(settings.cpu) + " (" + Why() +
                               "): running on any CPU");
    }
  }
  if (settings.fifo_priority > 0) {
    sched_param priority{};
    priority.sched_priority = settings.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &priority) == 0) {
      state.fifo_priority = settings.fifo_priority;
    } else {
      state.warnings.push_back("SCHED_FIFO " + std::to_string(settings.fifo_priority) + " not permitted (" + Why() +
                               "; needs root or CAP_SYS_NICE): running under the normal scheduler");
    }
  }
  return state;
}

long long MonotonicNs() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1000000000LL + t.tv_nsec;
}

void SleepUntil(long long deadline_ns, bool absolute) {
  timespec t;
  if (absolute) {
    t.tv_sec = deadline_ns / 1000000000LL;
    t.tv_nsec = deadline_ns % 1000000000LL;
    // EINTR: sleep again to the same deadline
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
    }
    return;
  }
  const long long left = deadline_ns - MonotonicNs();
  if (left <= 0) return;
  t.tv_sec = left / 1000000000LL;
  t.tv_nsec = left % 1000000000LL;
  timespec rest;
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &t, &rest) == EINTR) t = rest;
}

}  // namespace copac::firmware
