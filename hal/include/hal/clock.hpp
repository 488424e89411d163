#pragma once
// hal::MonotonicClock: the one source of time of the firmware, in microseconds, and the one way
// to wait for a time. The rooms (the cycle, the watchdogs, the tracker, the CAN master) read
// "scene time" through it and never learn how it relates to the wall clock: that is decided at
// the edge, by the clock handed to them (docs/firmware.md, "Clocks").
#include <cstdint>

namespace hal {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  virtual std::uint64_t now_us() const noexcept = 0;
  // Blocks until now_us() >= t_us (an absolute time of this clock); returns at once when past.
  virtual void sleep_until_us(std::uint64_t t_us) const noexcept = 0;
};

// CLOCK_MONOTONIC (clock_nanosleep with TIMER_ABSTIME, restarted on EINTR).
class SteadyClock final : public MonotonicClock {
 public:
  std::uint64_t now_us() const noexcept override;
  void sleep_until_us(std::uint64_t t_us) const noexcept override;
};

// The clock adapter of simulation under emulation (the e2e runs in a slow VM): scene time runs
// `scale` times slower than `wall`, from the moment of construction, where both read the same.
// Everything given this clock (periods, timeouts, ages, velocities) works in scene time; a
// process that sleeps to a scene deadline sleeps `scale` times longer in wall time. scale 1 (the
// arm's own runs) reads `wall` unchanged. The one place that knows the time scale.
class ScaledClock final : public MonotonicClock {
 public:
  ScaledClock(const MonotonicClock& wall, double scale) noexcept;
  std::uint64_t now_us() const noexcept override;
  void sleep_until_us(std::uint64_t t_us) const noexcept override;
  // A wall-clock span as scene time (e.g. a slack meant in wall seconds).
  [[nodiscard]] double scene_s(double wall_s) const noexcept { return wall_s / scale_; }
  // A scene span as wall time (e.g. to say how long a period is in wall time).
  [[nodiscard]] double wall_s(double scene_s) const noexcept { return scene_s * scale_; }
  [[nodiscard]] bool scaled() const noexcept { return scale_ != 1.0; }
  [[nodiscard]] double scale() const noexcept { return scale_; }

 private:
  const MonotonicClock& wall_;
  double scale_;
  std::uint64_t origin_us_;
};

}  // namespace hal
