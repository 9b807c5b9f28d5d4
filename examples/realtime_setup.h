// What a real-time control loop on Linux does before its first period, each part switchable so
// that its effect can be measured (examples/firmware_loop.cc): lock the memory, pre-fault the
// stack, pin the thread to one core, run it under SCHED_FIFO, and wake at absolute deadlines.
// A part the system refuses (no CAP_SYS_NICE, no CAP_IPC_LOCK, no such CPU) stays off with a
// warning, and RealtimeState says what is really in effect.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace copac::firmware {

struct RealtimeSettings {
  // mlockall(MCL_CURRENT | MCL_FUTURE): no page of the process is evicted, so a step never waits
  // for the kernel to bring one back, and pages mapped later are resident at once
  bool lock_memory = false;
  // bytes of stack written once before the loop, so the deepest frames of a step (Eigen's
  // packing buffers live on the stack) are resident and locked instead of faulting mid-period
  size_t prefault_stack = 0;
  int cpu = -1;           // pin the thread to this core (sched_setaffinity); -1 = any core
  int fifo_priority = 0;  // SCHED_FIFO at this priority (1-99): no normal task preempts it; 0 = off
  // each period by clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to its deadline; otherwise a
  // relative sleep for the time left, which a preemption just before it lengthens
  bool absolute_sleep = true;
};

struct RealtimeState {
  bool memory_locked = false;
  size_t stack_prefaulted = 0;
  int cpu = -1;
  int fifo_priority = 0;
  bool absolute_sleep = true;
  std::vector<std::string> warnings;  // one per part asked for that could not be had
  // One line, e.g. "mlockall on, stack pre-faulted 1024 KiB, CPU 1, SCHED_FIFO 80, absolute sleep".
  std::string Describe() const;
};

// Applies the settings to the calling thread and process, in the order that makes each part
// hold: lock first (so the pre-faulted stack stays resident), then pre-fault, pin, schedule.
RealtimeState ApplyRealtime(const RealtimeSettings& settings);

long long MonotonicNs();
// Until `deadline_ns` on CLOCK_MONOTONIC, absolutely or by a relative sleep (see above).
void SleepUntil(long long deadline_ns, bool absolute);

}  // namespace copac::firmware
