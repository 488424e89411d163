#include <ctime>

#include "hal/clock.hpp"
#include "hal/joint_bus.hpp"

namespace hal {

std::uint64_t SteadyClock::now_us() const noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U + static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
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
