#pragma once
// Counts heap allocations while a scope is open, so a test can show that a steady state does
// not allocate. Without AddressSanitizer the test executables replace the global operator new;
// under ASan (which replaces it itself) the sanitizer's malloc hook counts instead, so the
// sanitized CI run counts too.

namespace drl::test {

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
