#pragma once
// hal::MonotonicClock: the one source of time of the firmware, in microseconds.
#include <cstdint>

namespace hal {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  virtual std::uint64_t now_us() const noexcept = 0;
};

// CLOCK_MONOTONIC.
class SteadyClock final : public MonotonicClock {
 public:
  std::uint64_t now_us() const noexcept override;
};

}  // namespace hal
