#include <cerrno>
#include <cmath>
#include <ctime>

#include "hal/clock.hpp"
#include "hal/base/enum_names.hpp"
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
  static constexpr EnumNames<DriveState::kLost> kNames{
      "unknown",           "not ready to switch on", "switch on disabled",    "ready to switch on", "switched on",
      "operation enabled", "quick stop active",      "fault reaction active", "fault",              "lost"};
  return kNames.name(s);
}

const char* to_string(LinkLoss l) noexcept {
  static constexpr EnumNames<LinkLoss::kSecondMaster> kNames{
      "none", "heartbeat timeout", "drive dropped to NMT pre-operational", "drive dropped to NMT stopped",
      "statusword bit 9 (remote) clear", "second master on the bus"};
  return kNames.name(l);
}

namespace {
constexpr EnumNames<StartupFaultReset::kNone> kStartupFaultResetNames{"communication", "all", "none"};
}  // namespace

const char* to_string(StartupFaultReset p) noexcept { return kStartupFaultResetNames.name(p); }

bool parse_startup_fault_reset(const char* s, StartupFaultReset& out) noexcept {
  return s != nullptr && kStartupFaultResetNames.parse(s, out);
}

}  // namespace hal
