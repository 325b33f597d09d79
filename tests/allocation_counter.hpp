#pragma once
// Counts heap allocations (global operator new) while a scope is open, so a test can show that
// a steady state does not allocate. AddressSanitizer replaces operator new itself, so under
// ASan the counter is not compiled and kCountsAllocations is false: tests skip the count.

#include "drl/core/address_sanitizer.hpp"

namespace drl::test {

#if DRL_ADDRESS_SANITIZER
inline constexpr bool kCountsAllocations = false;
#else
inline constexpr bool kCountsAllocations = true;
#endif

/// Allocations made since the scope opened; counting stops when it closes.
class AllocationCount {
 public:
  AllocationCount();
  ~AllocationCount();
  AllocationCount(const AllocationCount&) = delete;
  AllocationCount& operator=(const AllocationCount&) = delete;
  long allocations() const;

 private:
  long start_;
};

}  // namespace drl::test
