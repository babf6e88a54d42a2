#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// GCC cannot see that these new and delete are a pair over malloc and free.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocs{0};
thread_local long t_allocs = 0;
void* counted(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  ++t_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

long engram::test::allocations() noexcept { return g_allocs.load(std::memory_order_relaxed); }
long engram::test::allocations_on_this_thread() noexcept { return t_allocs; }
