// The one replacement of the global operator new / delete of the test executables (see
// allocation_counter.hpp). Counting is off unless an AllocationCount is open.
#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>
#include <stdexcept>

#include "drl/core/address_sanitizer.hpp"

namespace {
std::atomic<int> g_open_counts{0};
std::atomic<long> g_allocations{0};
}  // namespace

#if DRL_ADDRESS_SANITIZER
#include <sanitizer/allocator_interface.h>

namespace {
void countMalloc(const volatile void*, std::size_t) {
  if (g_open_counts.load(std::memory_order_relaxed) > 0)
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void ignoreFree(const volatile void*) {}
// Installed before main (the test executables start no thread before it).
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree);
}  // namespace
#else
// A replaced global operator new / delete pair over malloc / free (GCC's
// -Wmismatched-new-delete cannot see that the pair is replaced together).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) {
  if (g_open_counts.load(std::memory_order_relaxed) > 0)
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace drl::test {

AllocationCount::AllocationCount() : start_(g_allocations.load()) {
#if DRL_ADDRESS_SANITIZER
  if (g_hooks_installed == 0) throw std::runtime_error("the sanitizer's malloc hook is missing");
#endif
  ++g_open_counts;
}
AllocationCount::~AllocationCount() { --g_open_counts; }
long AllocationCount::allocations() const { return g_allocations.load() - start_; }

}  // namespace drl::test
