// The allocation counter must see allocations in every build, the sanitized one included:
// otherwise the no-allocation tests would pass without checking anything.
#include "support/alloc_counter.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdlib>
#include <memory>

namespace copac::testing {
namespace {

TEST(AllocationCounter, SeesMallocNewAndEigen) {
  size_t after_malloc = 0, after_new = 0, after_eigen = 0;
  {
    AllocationCounter counter;
    void* volatile p = std::malloc(64);
    after_malloc = counter.count();
    std::free(p);
    auto q = std::make_unique<int[]>(16);
    after_new = counter.count();
    Eigen::MatrixXf m(32, 32);
    m.setZero();
    after_eigen = counter.count();
  }
  EXPECT_GE(after_malloc, 1u);
  EXPECT_GE(after_new, after_malloc + 1);
  EXPECT_GE(after_eigen, after_new + 1);
}

TEST(AllocationCounter, StaysAtZeroWhenNothingAllocates) {
  AllocationCounter counter;
  const size_t before = counter.count();
  double stack[8] = {};
  stack[3] = 1.0;
  EXPECT_EQ(counter.count(), before);
  EXPECT_EQ(stack[3], 1.0);
}

}  // namespace
}  // namespace copac::testing
