#pragma once
// The CiA 402 drive profile, both ends of it: the objects this project uses, statusword decoding,
// controlword commands, and the factor group that gives the objects' units (the master converts
// with it, a device reports in it). Pure and constexpr where it can be; no heap, no exceptions.
#include <cstdint>

#include "hal/joint_bus.hpp"

namespace can::co {

namespace obj {
inline constexpr std::uint16_t kDeviceType = 0x1000;        // u32: profile in bits 0-15 (402)
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kErrorHistory = 0x1003;     // pre-defined error field: 0 count, 1 newest (u32, code in bits 0-15)
inline constexpr std::uint16_t kCyclePeriod = 0x1006;       // u32 us: communication cycle period
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;  // sub 1: u32 (node << 16) | ms
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;  // u16 ms
inline constexpr std::uint16_t kIdentity = 0x1018;          // 1 vendor, 2 product, 3 revision, 4 serial
inline constexpr std::uint16_t kErrorBehaviour = 0x1029;    // sub 1: communication error (u8)
inline constexpr std::uint16_t kRpdoComm = 0x1400;          // + n-1: 1 COB-ID, 2 transmission type
inline constexpr std::uint16_t kRpdoMap = 0x1600;           // + n-1: 0 count, 1..8 (index << 16 | sub << 8 | bits)
inline constexpr std::uint16_t kTpdoComm = 0x1800;
inline constexpr std::uint16_t kTpdoMap = 0x1A00;
inline constexpr std::uint16_t kAbortConnection = 0x6007;   // i16 option code
inline constexpr std::uint16_t kQuickStopOption = 0x605A;   // i16 option code
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;  // 1 value u8, 2 index i8 (10^index s)
inline constexpr std::uint16_t kSupportedModes = 0x6502;    // u32, bit 8 = cyclic synchronous velocity
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
inline constexpr std::uint16_t kVelocityActual16 = 0x2100;  // manufacturer: i16, 0x606C / 100
inline constexpr std::uint16_t kEncoderResolution = 0x608F;  // 1 increments, 2 motor revolutions (u32)
inline constexpr std::uint16_t kGearRatio = 0x6091;          // 1 motor revolutions, 2 shaft revolutions (u32)
inline constexpr std::uint16_t kSiUnitVelocity = 0x60A9;     // u32, CiA 303-2 unit code
}  // namespace obj

inline constexpr std::int8_t kModeCyclicSyncVelocity = 9;
inline constexpr std::uint32_t kSupportsCsv = 1U << 8;     // 0x6502 bit for mode 9
inline constexpr std::uint16_t kProfile = 402;             // 0x1000 bits 0-15
inline constexpr std::uint32_t kPdoDisabled = 0x80000000U; // COB-ID bit 31: PDO not valid
// A PDO mapping entry: object index, sub-index and length in bits.
constexpr std::uint32_t map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}

namespace cw {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;  // rising edge of bit 7
inline constexpr std::uint16_t kHalt = 0x0100;
}  // namespace cw

namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 0x0001;
inline constexpr std::uint16_t kSwitchedOn = 0x0002;
inline constexpr std::uint16_t kOperationEnabled = 0x0004;
inline constexpr std::uint16_t kFault = 0x0008;
inline constexpr std::uint16_t kVoltageEnabled = 0x0010;
inline constexpr std::uint16_t kQuickStop = 0x0020;  // active low: 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 0x0040;
inline constexpr std::uint16_t kWarning = 0x0080;
inline constexpr std::uint16_t kRemote = 0x0200;
inline constexpr std::uint16_t kTargetReached = 0x0400;
inline constexpr std::uint16_t kInternalLimit = 0x0800;
}  // namespace sw

// The state a statusword encodes (masks 0x4F / 0x6F as in CiA 402).
constexpr hal::DriveState decode_state(std::uint16_t s) noexcept {
  if ((s & 0x4FU) == 0x00U) return hal::DriveState::kNotReadyToSwitchOn;
  if ((s & 0x4FU) == 0x40U) return hal::DriveState::kSwitchOnDisabled;
  if ((s & 0x6FU) == 0x21U) return hal::DriveState::kReadyToSwitchOn;
  if ((s & 0x6FU) == 0x23U) return hal::DriveState::kSwitchedOn;
  if ((s & 0x6FU) == 0x27U) return hal::DriveState::kOperationEnabled;
  if ((s & 0x6FU) == 0x07U) return hal::DriveState::kQuickStopActive;
  if ((s & 0x4FU) == 0x0FU) return hal::DriveState::kFaultReactionActive;
  if ((s & 0x4FU) == 0x08U) return hal::DriveState::kFault;
  return hal::DriveState::kUnknown;
}

// The statusword state bits of a state (other bits zero).
constexpr std::uint16_t encode_state(hal::DriveState s) noexcept {
  switch (s) {
    case hal::DriveState::kNotReadyToSwitchOn: return 0x0000;
    case hal::DriveState::kSwitchOnDisabled: return 0x0040;
    case hal::DriveState::kReadyToSwitchOn: return 0x0021;
    case hal::DriveState::kSwitchedOn: return 0x0023;
    case hal::DriveState::kOperationEnabled: return 0x0027;
    case hal::DriveState::kQuickStopActive: return 0x0007;
    case hal::DriveState::kFaultReactionActive: return 0x000F;
    case hal::DriveState::kFault: return 0x0008;
    default: return 0x0000;
  }
}

// The controlword that takes a drive in `s` one transition closer to Operation enabled
// (CiA 402 transitions 2, 3, 4); in Operation enabled it keeps it there.
constexpr std::uint16_t next_enable_command(hal::DriveState s) noexcept {
  switch (s) {
    case hal::DriveState::kSwitchOnDisabled: return cw::kShutdown;        // -> ready to switch on
    case hal::DriveState::kReadyToSwitchOn: return cw::kSwitchOn;         // -> switched on
    case hal::DriveState::kSwitchedOn: return cw::kEnableOperation;       // -> operation enabled
    case hal::DriveState::kOperationEnabled: return cw::kEnableOperation;
    case hal::DriveState::kQuickStopActive: return cw::kQuickStop;        // stay until stopped
    default: return cw::kDisableVoltage;
  }
}

// The CiA 402 factor group. Position actual (0x6064) counts encoder
// increments: 0x608F:1 increments per 0x608F:2 motor revolutions, the motor turning 0x6091:1 times
// per 0x6091:2 turns of the joint. Target and actual velocity (0x60FF, 0x606C) are in the unit of
// 0x60A9 at the joint (CiA 303-2 coding: bits 31-24 power of ten (i8), 23-16 numerator unit,
// 15-8 denominator unit, 7-0 zero); 0x2100, the 16-bit copy of 0x606C, is in 100 of those units.
struct FactorGroup {
  std::uint32_t encoder_increments = 65536;    // 0x608F:1
  std::uint32_t encoder_revolutions = 1;       // 0x608F:2 (motor revolutions)
  std::uint32_t gear_motor_revolutions = 100;  // 0x6091:1
  std::uint32_t gear_shaft_revolutions = 1;    // 0x6091:2
  std::uint32_t si_unit_velocity = 0xFA100300; // 0x60A9: 10^-6 rad/s
};
// SI units of one increment of each object.
struct DriveUnits {
  double position_rad = 0.0;      // 0x6064
  double velocity_rad_s = 0.0;    // 0x60FF, 0x606C
  double velocity16_rad_s = 0.0;  // 0x2100
};
// The CiA 303-2 codes of 0x60A9 known here: numerators rad (0x10), degree (0x41),
// revolution (0xB4); denominators s (0x03), min (0x47); prefixes 10^-9..10^3.
namespace si {
inline constexpr std::uint8_t kRadian = 0x10;
inline constexpr std::uint8_t kDegree = 0x41;
inline constexpr std::uint8_t kRevolution = 0xB4;
inline constexpr std::uint8_t kSecond = 0x03;
inline constexpr std::uint8_t kMinute = 0x47;
constexpr std::uint32_t velocity(std::int8_t prefix, std::uint8_t num, std::uint8_t den) noexcept {
  return (static_cast<std::uint32_t>(static_cast<std::uint8_t>(prefix)) << 24) |
         (static_cast<std::uint32_t>(num) << 16) | (static_cast<std::uint32_t>(den) << 8);
}
}  // namespace si
// rad/s per increment of a 0x60A9 code; false for a code outside the list above.
bool si_velocity_unit(std::uint32_t code, double& rad_s) noexcept;
// The units of a factor group; false (nothing written) for a zero ratio or an unknown 0x60A9 code.
bool units_of(const FactorGroup& f, DriveUnits& out) noexcept;

}  // namespace can::co
