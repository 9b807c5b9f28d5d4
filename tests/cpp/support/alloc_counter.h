// Counts heap allocations made by this thread while a counter is alive.
// A plain build interposes the C allocator (malloc/calloc/realloc) in the test executable, so it
// sees Eigen, operator new and everything else that allocates. Under AddressSanitizer, which owns
// malloc itself and refuses a second interposer, the counter registers a sanitizer allocation
// hook instead: the sanitizer calls it for every allocation of its own allocator (malloc, calloc,
// realloc, operator new, aligned allocations), so the count is as real as in the plain build.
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
