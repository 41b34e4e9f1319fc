// Proof that a code path does not touch the heap (after drake's limit_malloc.h).
//
// Linking shake::test_support into a test binary replaces the global operator new / delete
// (every overload: plain, array, nothrow, aligned, sized) and the C allocator entry points
// (malloc, calloc, realloc, free, aligned_alloc, posix_memalign, memalign), so Eigen's and C
// libraries' allocations are seen too. Under ASan or TSan, whose runtime owns those, it counts
// through the hooks their allocator calls for every block instead. Counting is per thread and
// only while a probe or guard is armed on that thread; everything else passes straight through.
//
//   { shake::test::NoAllocGuard guard("1000 servo ticks");  // fails the test if ...
//     for (int i = 0; i < 1000; ++i) tick(); }               // ... anything allocated here
#pragma once

#include <cstddef>

namespace shake::test {

/// Counts heap allocations and deallocations of the calling thread while armed; never fails.
class AllocationProbe {
 public:
  AllocationProbe() noexcept;  ///< arms
  ~AllocationProbe();          ///< disarms (if still armed)
  AllocationProbe(const AllocationProbe&) = delete;
  AllocationProbe& operator=(const AllocationProbe&) = delete;

  /// Stops counting; the counts stay readable.
  void disarm() noexcept;
  [[nodiscard]] std::size_t allocations() const noexcept;
  [[nodiscard]] std::size_t deallocations() const noexcept;

 private:
  bool armed_ = true;
  std::size_t alloc_start_ = 0;
  std::size_t free_start_ = 0;
  std::size_t alloc_end_ = 0;
  std::size_t free_end_ = 0;
};

/// RAII: ADD_FAILURE (naming `what` and the counts, at the guard's file:line) if any heap
/// allocation or deallocation happened on this thread while it was alive.
class NoAllocGuard {
 public:
  explicit NoAllocGuard(const char* what = "guarded section", const char* file = __builtin_FILE(),
                        int line = __builtin_LINE()) noexcept;
  ~NoAllocGuard();
  NoAllocGuard(const NoAllocGuard&) = delete;
  NoAllocGuard& operator=(const NoAllocGuard&) = delete;

 private:
  const char* what_;
  const char* file_;
  int line_;
  AllocationProbe probe_;
};

/// Built under ASan or TSan (the counts come from their allocator's hooks).
bool under_sanitizer() noexcept;
/// Built under TSan, whose runtime (clang 14's) runs no hook for posix_memalign: the one C
/// allocation the guard does not see there (malloc, calloc, realloc and every operator new it
/// does; measured, tests/daemon/test_rt_no_alloc_guard.cpp).
bool under_thread_sanitizer() noexcept;

}  // namespace shake::test
