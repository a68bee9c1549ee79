#pragma once
// Counts global heap allocations. Include from exactly one source file of a
// test executable: it replaces the global operator new/delete.

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdlib>
#include <new>

namespace locoman::test {
inline std::atomic<long> g_allocations{0};
inline long allocationCount() { return g_allocations.load(); }
}  // namespace locoman::test

void* operator new(std::size_t n) {
  ++locoman::test::g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
