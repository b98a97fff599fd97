#pragma once
// Counts every heap allocation of a test executable, so that a test can assert that a hot path
// allocates nothing. The C allocator itself is interposed: malloc, calloc, realloc,
// aligned_alloc, posix_memalign, memalign and valloc of the executable count and forward to
// glibc's __libc_* entry points. That sees what a replaced operator new alone would miss: Eigen's
// heap matrices (Eigen allocates through std::malloc), C strings and libraries written in C. The
// C++ operator new of libstdc++ calls malloc, so it is counted as well.
//
// Include from exactly ONE source file per test executable (the interposed functions must be
// defined once). Under AddressSanitizer the sanitizer owns malloc; the counter is then off
// (kCountsAllocations is false) and the allocation tests skip.
#include <malloc.h>
#include <atomic>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define MOBIMO_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MOBIMO_TEST_ASAN 1
#endif
#endif

namespace mobimo::test_support {

#ifdef MOBIMO_TEST_ASAN
inline constexpr bool kCountsAllocations = false;
#else
inline constexpr bool kCountsAllocations = true;
#endif

inline std::atomic<long> allocation_count{0};
inline std::atomic<bool> counting_allocations{false};

inline void countAllocation() {
  if (counting_allocations.load(std::memory_order_relaxed))
    allocation_count.fetch_add(1, std::memory_order_relaxed);
}

/// Counts the allocations (malloc family, hence also operator new) made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() {
    allocation_count = 0;
    counting_allocations = true;
  }
  ~AllocationCounter() { counting_allocations = false; }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  long count() const { return allocation_count.load(); }
};

}  // namespace mobimo::test_support

#ifndef MOBIMO_TEST_ASAN
// glibc's own allocator entry points (exported by libc.so.6 for exactly this purpose).
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_memalign(alignment, size);
}
void* valloc(std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  return __libc_memalign(4096, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  mobimo::test_support::countAllocation();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* pointer) noexcept {
  __libc_free(pointer);
}
}
#endif
