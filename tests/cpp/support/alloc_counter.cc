#include "support/alloc_counter.h"

#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* ptr, size_t size);
}

namespace {
thread_local bool g_counting = false;
thread_local size_t g_count = 0;
}  // namespace

extern "C" {
void* malloc(size_t size) {
  if (g_counting) ++g_count;
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  if (g_counting) ++g_count;
  return __libc_calloc(n, size);
}
void* realloc(void* ptr, size_t size) {
  if (g_counting) ++g_count;
  return __libc_realloc(ptr, size);
}
}

namespace copac::testing {

AllocationCounter::AllocationCounter() {
  g_count = 0;
  g_counting = true;
}
AllocationCounter::~AllocationCounter() { g_counting = false; }
size_t AllocationCounter::count() const { return g_count; }

}  // namespace copac::testing
