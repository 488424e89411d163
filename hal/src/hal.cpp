#include <cerrno>
#include <cmath>
#include <ctime>

#include "hal/clock.hpp"
#include "hal/joint_bus.hpp"

namespace hal {

std::uint64_t SteadyClock::now_us() const noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U + static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
}

void SteadyClock::sleep_until_us(std::uint64_t t_us) const noexcept {
  const timespec ts{static_cast<time_t>(t_us / 1000000U), static_cast<long>((t_us % 1000000U) * 1000U)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

ScaledClock::ScaledClock(const MonotonicClock& wall, double scale) noexcept
    : wall_{wall}, scale_{scale > 0.0 && std::isfinite(scale) ? scale : 1.0}, origin_us_{wall.now_us()} {}

std::uint64_t ScaledClock::now_us() const noexcept {
  const std::uint64_t w = wall_.now_us();
  if (scale_ == 1.0 || w <= origin_us_) return w;
  return origin_us_ + static_cast<std::uint64_t>(static_cast<double>(w - origin_us_) / scale_);
}

void ScaledClock::sleep_until_us(std::uint64_t t_us) const noexcept {
  if (scale_ == 1.0 || t_us <= origin_us_) {
    wall_.sleep_until_us(t_us);
    return;
  }
  // Rounded up, so that now_us() has reached t_us on waking.
  wall_.sleep_until_us(origin_us_ + static_cast<std::uint64_t>(std::ceil(static_cast<double>(t_us - origin_us_) * scale_)));
}

const char* to_string(DriveState s) noexcept {
  switch (s) {
    case DriveState::kUnknown: return "unknown";
    case DriveState::kNotReadyToSwitchOn: return "not ready to switch on";
    case DriveState::kSwitchOnDisabled: return "switch on disabled";
    case DriveState::kReadyToSwitchOn: return "ready to switch on";
    case DriveState::kSwitchedOn: return "switched on";
    case DriveState::kOperationEnabled: return "operation enabled";
    case DriveState::kQuickStopActive: return "quick stop active";
    case DriveState::kFaultReactionActive: return "fault reaction active";
    case DriveState::kFault: return "fault";
    case DriveState::kLost: return "lost";
  }
  return "?";
}

const char* to_string(LinkLoss l) noexcept {
  switch (l) {
    case LinkLoss::kNone: return "none";
    case LinkLoss::kHeartbeatTimeout: return "heartbeat timeout";
    case LinkLoss::kPreOperational: return "drive dropped to NMT pre-operational";
    case LinkLoss::kStopped: return "drive dropped to NMT stopped";
    case LinkLoss::kNotRemote: return "statusword bit 9 (remote) clear";
    case LinkLoss::kSecondMaster: return "second master on the bus";
  }
  return "?";
}

}  // namespace hal
