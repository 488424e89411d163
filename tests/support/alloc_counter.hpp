#pragma once
// Counts heap allocations made by this process, for the "no heap in the control cycle" tests.
//
// Every path to the heap ends in malloc/calloc/realloc/aligned_alloc/posix_memalign/memalign
// (operator new included, in libstdc++ and in CppUTest's leak detector alike), so the counter
// interposes those. Under AddressSanitizer, whose runtime owns malloc, it uses the sanitizer's
// allocation hooks instead. Counting is off until an AllocScope opens.
#include <cstdint>

namespace ivpf::test {

struct AllocStats {
  std::uint64_t allocations = 0;
  std::uint64_t bytes = 0;
};

// True when this binary's allocation counting is live (false under valgrind, which replaces
// malloc behind our back; tests then report and skip the zero assertion rather than pass falsely).
bool alloc_counting_available();

// Counts allocations made on the calling thread while it is alive.
class AllocScope {
 public:
  AllocScope();
  ~AllocScope();
  AllocScope(const AllocScope&) = delete;
  AllocScope& operator=(const AllocScope&) = delete;
  [[nodiscard]] AllocStats stats() const;

 private:
  AllocStats start_;
};

}  // namespace ivpf::test
