#include "rl/twin_worker.h"

#include <atomic>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace copac::rl {
namespace {

TEST(TwinWorker, RunsEachIndexOnceAndIndexOneOnAnotherThread) {
  for (bool parallel : {false, true}) {
    SCOPED_TRACE(parallel);
    TwinWorker twin(parallel);
    EXPECT_EQ(twin.parallel(), parallel);
    for (int round = 0; round < 1000; ++round) {
      int calls[2] = {0, 0};
      std::thread::id ids[2];
      twin.Run([&](int i) {
        ++calls[i];
        ids[i] = std::this_thread::get_id();
      });
      ASSERT_EQ(calls[0], 1);
      ASSERT_EQ(calls[1], 1);
      ASSERT_EQ(ids[0], std::this_thread::get_id());
      ASSERT_EQ(ids[1] != ids[0], parallel);
    }
  }
}

TEST(TwinWorker, RethrowsAfterBothIndicesFinished) {
  TwinWorker twin(true);
  for (int failing : {0, 1}) {
    std::atomic<int> finished{0};
    try {
      twin.Run([&](int i) {
        if (i == failing) throw std::runtime_error("index " + std::to_string(i));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ++finished;
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "index " + std::to_string(failing));
    }
    EXPECT_EQ(finished.load(), 1);  // the other index ran to its end before Run returned
  }
  int calls = 0;
  twin.Run([&](int) { ++calls; });  // still usable after a failure
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace copac::rl
