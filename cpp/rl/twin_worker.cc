#include "rl/twin_worker.h"

#include <chrono>

namespace copac::rl {
namespace {

// Waking a sleeping thread costs tens of microseconds on this kind of (virtual) machine, as
// much as a whole small-network section of an update, so both sides first spin for this long.
constexpr std::chrono::microseconds kSpin{100};

// Spins until ready() or kSpin has passed; true if ready.
template <class Ready>
bool SpinUntil(Ready ready) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (ready()) return true;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    if (std::chrono::steady_clock::now() >= until) return false;
  }
}

}  // namespace

TwinWorker::TwinWorker(bool parallel) {
  if (parallel) helper_ = std::thread([this] { HelperLoop(); });
}

TwinWorker::~TwinWorker() {
  if (!parallel()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  posted_cv_.notify_one();
  helper_.join();
}

void TwinWorker::HelperLoop() {
  uint64_t seen = 0;
  for (;;) {
    if (!SpinUntil([&] { return posted_.load(std::memory_order_acquire) != seen; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      posted_cv_.wait(lock, [&] { return stop_ || posted_.load(std::memory_order_acquire) != seen; });
      if (stop_) return;
    }
    seen = posted_.load(std::memory_order_acquire);
    try {
      call_(fn_, 1);
    } catch (...) {
      helper_error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.store(seen, std::memory_order_release);
    }
    done_cv_.notify_one();
  }
}

void TwinWorker::RunPair(Call call, void* fn) {
  call_ = call;  // published to the helper by the release increment of posted_
  fn_ = fn;
  uint64_t ticket;
  {
    std::lock_guard<std::mutex> lock(mutex_);  // so that a helper about to sleep sees it
    ticket = posted_.fetch_add(1, std::memory_order_release) + 1;
  }
  posted_cv_.notify_one();
  std::exception_ptr own_error;
  try {
    call(fn, 0);
  } catch (...) {
    own_error = std::current_exception();
  }
  // fn lives in the caller's frame: wait for the helper even when index 0 failed
  if (!SpinUntil([&] { return done_.load(std::memory_order_acquire) == ticket; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [&] { return done_.load(std::memory_order_acquire) == ticket; });
  }
  std::exception_ptr helper_error = std::move(helper_error_);  // written before done_ was released
  helper_error_ = nullptr;
  if (own_error) std::rethrow_exception(own_error);
  if (helper_error) std::rethrow_exception(helper_error);
}

}  // namespace copac::rl
