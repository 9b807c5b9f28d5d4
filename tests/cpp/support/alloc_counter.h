// Counts calls to malloc/calloc/realloc made by this thread while a counter is alive.
// Works by interposing the C allocator in the test executable, so it sees Eigen, operator
// new and everything else that allocates.
#pragma once

#include <cstddef>

namespace copac::testing {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  size_t count() const;
};

}  // namespace copac::testing
