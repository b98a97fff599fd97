#pragma once
// Replaces the global operator new/delete of a test executable by counting versions, so a test
// can assert that a hot path allocates nothing (the nothrow forms of libstdc++ call these). Include
// from exactly ONE source file per test executable (the replacement functions must be defined
// once).
#include <atomic>
#include <cstdlib>
#include <new>

namespace mobimo::test_support {

inline std::atomic<long> allocation_count{0};
inline std::atomic<bool> counting_allocations{false};

inline void* countedAllocation(std::size_t size) {
  if (counting_allocations.load(std::memory_order_relaxed))
    allocation_count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

inline void* countedAlignedAllocation(std::size_t size, std::align_val_t alignment) {
  if (counting_allocations.load(std::memory_order_relaxed))
    allocation_count.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(alignment);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}

/// Counts the allocations made while it is alive.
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

void* operator new(std::size_t size) {
  return mobimo::test_support::countedAllocation(size);
}
void* operator new[](std::size_t size) {
  return mobimo::test_support::countedAllocation(size);
}
void* operator new(std::size_t size, std::align_val_t a) {
  return mobimo::test_support::countedAlignedAllocation(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return mobimo::test_support::countedAlignedAllocation(size, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
