// Runs a task for index 0 on the calling thread and for index 1 on a helper thread that lives as
// long as this object, so that SAC's twin critics (and its two actor passes) use two cores. Each
// index does exactly the arithmetic it would do alone, so results are bitwise those of running
// f(0) then f(1), which is what a serial TwinWorker does. Run does not allocate.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>

namespace copac::rl {

class TwinWorker {
 public:
  explicit TwinWorker(bool parallel);
  ~TwinWorker();
  TwinWorker(const TwinWorker&) = delete;
  TwinWorker& operator=(const TwinWorker&) = delete;

  bool parallel() const { return helper_.joinable(); }

  // f(0) and f(1); returns when both are done. An exception from either is rethrown here
  // after both have finished (the one from index 0 first).
  template <class F>
  void Run(F&& f) {
    using Fn = std::remove_reference_t<F>;
    if (!parallel()) {
      f(0);
      f(1);
      return;
    }
    RunPair([](void* fn, int index) { (*static_cast<Fn*>(fn))(index); }, &f);
  }

 private:
  using Call = void (*)(void*, int);
  void RunPair(Call call, void* fn);
  void HelperLoop();

  std::mutex mutex_;
  std::condition_variable posted_cv_, done_cv_;
  Call call_ = nullptr;  // the posted task, written before posted_ is incremented
  void* fn_ = nullptr;
  std::atomic<uint64_t> posted_{0}, done_{0};  // tasks posted, and the last one the helper finished
  bool stop_ = false;                          // under mutex_
  std::exception_ptr helper_error_;            // the helper's, read after done_ says it finished
  std::thread helper_;                         // last, so that it starts after the members it reads
};

}  // namespace copac::rl
