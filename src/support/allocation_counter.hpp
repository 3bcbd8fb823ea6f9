// Counts heap allocations by replacing the global operator new/delete.
//
// Include this header in exactly ONE translation unit of a test or benchmark binary (never in the
// library): it defines the replaceable global allocation functions. Then
//   naowalk::AllocationCounter::reset(); ...cycle...; CHECK_EQ(naowalk::AllocationCounter::count(), 0);
// This is how the "no heap allocation after construction" rule is proven, not just claimed.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace naowalk {

struct AllocationCounter {
  static std::atomic<long>& counter() {
    static std::atomic<long> n{0};
    return n;
  }
  static void reset() { counter().store(0, std::memory_order_relaxed); }
  static long count() { return counter().load(std::memory_order_relaxed); }
};

}  // namespace naowalk

inline void* naowalkCountedAlloc(std::size_t n) {
  naowalk::AllocationCounter::counter().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

inline void* naowalkCountedAlignedAlloc(std::size_t n, std::align_val_t al) {
  naowalk::AllocationCounter::counter().fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, ((n ? n : 1) + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}

void* operator new(std::size_t n) { return naowalkCountedAlloc(n); }
void* operator new[](std::size_t n) { return naowalkCountedAlloc(n); }
void* operator new(std::size_t n, std::align_val_t a) { return naowalkCountedAlignedAlloc(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return naowalkCountedAlignedAlloc(n, a); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try { return naowalkCountedAlloc(n); } catch (...) { return nullptr; }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try { return naowalkCountedAlloc(n); } catch (...) { return nullptr; }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
