#include <CppUTest/TestHarness.h>

#include <cstdlib>
#include <memory>

#include "alloc_counter.hpp"

// Given the allocation counter, when code allocates, then it is counted: the zero-allocation
// assertions elsewhere would otherwise prove nothing.
TEST_GROUP(AllocCounter){};

TEST(AllocCounter, CountsMallocAndNew) {
  if (!ivpf::test::alloc_counting_available()) {
    UT_PRINT("allocation counting unavailable in this environment (valgrind?)");
    return;
  }
  ivpf::test::AllocScope scope;
  void* volatile p = std::malloc(100);
  std::free(p);
  auto q = std::make_unique<int[]>(50);
  q.reset();
  CHECK_EQUAL(2U, scope.stats().allocations);
  CHECK(scope.stats().bytes >= 300U);
}

TEST(AllocCounter, IdleScopeCountsNothing) {
  ivpf::test::AllocScope scope;
  volatile int x = 3;
  x = x + 1;
  CHECK_EQUAL(0U, scope.stats().allocations);
}
