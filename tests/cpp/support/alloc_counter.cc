#include "support/alloc_counter.h"

#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define COPAC_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COPAC_UNDER_ASAN 1
#endif
#endif

namespace {
thread_local bool g_counting = false;
thread_local size_t g_count = 0;
}  // namespace

#ifdef COPAC_UNDER_ASAN

#include <sanitizer/allocator_interface.h>

namespace {
void CountAllocation(const volatile void*, size_t) {
  if (g_counting) ++g_count;
}
void IgnoreFree(const volatile void*) {}

// registered before main, so that every test's counter sees the hook
const bool g_hook_installed = [] {
  if (__sanitizer_install_malloc_and_free_hooks(CountAllocation, IgnoreFree) == 0) std::abort();
  return true;
}();
}  // namespace

#else

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* ptr, size_t size);
}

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

#endif

namespace copac::testing {

AllocationCounter::AllocationCounter() {
  g_count = 0;
  g_counting = true;
}
AllocationCounter::~AllocationCounter() { g_counting = false; }
size_t AllocationCounter::count() const { return g_count; }

}  // namespace copac::testing
