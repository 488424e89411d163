// The operating modes the master drives (CiA 402 0x6060/0x6502) and the words for what it does
// with an optional object.
#include "can/master/master.hpp"

namespace can::master {

const char* to_string(OperatingMode m) noexcept {
  switch (m) {
    case OperatingMode::kProfileVelocity: return "profile velocity (3)";
    case OperatingMode::kInterpolatedPosition: return "interpolated position (7)";
    case OperatingMode::kCyclicSyncPosition: return "cyclic synchronous position (8)";
    case OperatingMode::kCyclicSyncVelocity: return "cyclic synchronous velocity (9)";
  }
  return "?";
}

std::uint32_t supported_mode_bit(OperatingMode m) noexcept {
  switch (m) {  // CiA 402 0x6502: bit 2 pv, 6 ip, 7 csp, 8 csv
    case OperatingMode::kProfileVelocity: return 1U << 2;
    case OperatingMode::kInterpolatedPosition: return 1U << 6;
    case OperatingMode::kCyclicSyncPosition: return 1U << 7;
    case OperatingMode::kCyclicSyncVelocity: return 1U << 8;
  }
  return 0;
}

std::uint16_t mode_target(OperatingMode m) noexcept {
  switch (m) {
    case OperatingMode::kCyclicSyncPosition: return 0x607A;    // target position
    case OperatingMode::kInterpolatedPosition: return 0x60C1;  // interpolation data record, sub 1
    default: return co::obj::kTargetVelocity;
  }
}

bool position_mode(OperatingMode m) noexcept {
  return m == OperatingMode::kCyclicSyncPosition || m == OperatingMode::kInterpolatedPosition;
}

const char* to_string(ObjectUse u) noexcept {
  return u == ObjectUse::kWrite ? "written" : u == ObjectUse::kCheck ? "checked" : "skipped";
}

}  // namespace can::master
