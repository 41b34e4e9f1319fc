// The no-allocation guard must see every way of reaching the heap, and must fail when it does.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "support/no_alloc_guard.hpp"

namespace rt_no_alloc_guard_test {
namespace {

using shake::test::AllocationProbe;
using shake::test::NoAllocGuard;

// Keeps the optimiser from eliding a new/delete pair it can see through.
void escape(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

struct alignas(64) CacheLine {
  double v[8];
};

TEST(NoAllocGuard, ProbeCountsEveryOperatorNewOverload) {
  AllocationProbe probe;
  auto* a = new int(1);
  escape(a);
  delete a;
  auto* b = new int[4];
  escape(b);
  delete[] b;
  auto* c = new (std::nothrow) int(2);
  escape(c);
  delete c;
  auto* d = new (std::nothrow) int[3];
  escape(d);
  delete[] d;
  auto* e = new CacheLine{};  // aligned new
  escape(e);
  const auto e_address = reinterpret_cast<std::uintptr_t>(e);
  delete e;
  auto* f = new CacheLine[2];
  escape(f);
  delete[] f;
  auto* g = new (std::nothrow) CacheLine{};
  escape(g);
  delete g;
  probe.disarm();
  EXPECT_EQ(probe.allocations(), 7U);
  EXPECT_EQ(probe.deallocations(), 7U);
  EXPECT_EQ(e_address % 64U, 0U);
}

TEST(NoAllocGuard, ProbeCountsLibraryAllocations) {
  AllocationProbe probe;
  std::vector<double> v;
  v.push_back(1.0);
  escape(v.data());
  std::string s(100, 'x');  // beyond the small-string buffer
  escape(s.data());
  auto p = std::make_shared<int>(3);
  escape(p.get());
  EXPECT_GE(probe.allocations(), 3U);
}

TEST(NoAllocGuard, ProbeCountsTheCAllocatorAndEigen) {
  AllocationProbe probe;
  void* m = std::malloc(32);
  escape(m);
  std::free(m);
  void* c = std::calloc(4, 8);
  escape(c);
  c = std::realloc(c, 64);
  escape(c);
  std::free(c);
  void* al = nullptr;
  ASSERT_EQ(posix_memalign(&al, 64, 128), 0);
  escape(al);
  std::free(al);
  // Under TSan, posix_memalign runs no hook (no_alloc_guard.hpp): the other three are seen.
  EXPECT_EQ(probe.allocations(), shake::test::under_thread_sanitizer() ? 3U : 4U);
  // A sanitizer's realloc is a new block and the old one freed, and its hooks see both.
  EXPECT_EQ(probe.deallocations(), shake::test::under_sanitizer() ? 4U : 3U);

  AllocationProbe eigen;
  Eigen::MatrixXd dynamic = Eigen::MatrixXd::Identity(16, 16);  // Eigen allocates with malloc
  escape(dynamic.data());
  EXPECT_GE(eigen.allocations(), 1U);
}

TEST(NoAllocGuard, FixedSizeWorkDoesNotCount) {
  AllocationProbe probe;
  Eigen::Matrix<double, 6, 8> j = Eigen::Matrix<double, 6, 8>::Constant(0.5);
  Eigen::Matrix<double, 8, 1> u = j.transpose() * Eigen::Matrix<double, 6, 1>::Ones();
  escape(u.data());
  EXPECT_EQ(probe.allocations(), 0U);
  EXPECT_DOUBLE_EQ(u(3), 3.0);
}

TEST(NoAllocGuard, CountsOnlyTheArmedThread) {
  AllocationProbe probe;
  std::vector<int>* other = nullptr;
  // The thread object itself allocates its state here; measure only what the worker does.
  std::size_t before_join = 0;
  {
    std::thread t([&other] { other = new std::vector<int>(1000, 1); });
    before_join = probe.allocations();
    t.join();
  }
  EXPECT_EQ(probe.allocations(), before_join) << "the worker's allocation must not count here";
  delete other;
}

TEST(NoAllocGuard, PassesWhenNothingAllocates) {
  std::vector<double> buffer(256, 0.0);  // sized before arming
  {
    NoAllocGuard guard("filling a preallocated buffer");
    for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<double>(i);
  }
  EXPECT_DOUBLE_EQ(buffer.back(), 255.0);
}

void allocate_under_guard() {
  NoAllocGuard guard("deliberate allocation");
  std::vector<int> v(10, 1);
  escape(v.data());
}

TEST(NoAllocGuard, FailsTheTestWhenSomethingAllocates) {
  EXPECT_NONFATAL_FAILURE(allocate_under_guard(), "deliberate allocation: 1 heap allocation(s)");
}

}  // namespace
}  // namespace rt_no_alloc_guard_test
