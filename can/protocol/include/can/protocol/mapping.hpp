#pragma once
// The project's fixed PDO mapping and the obstacle-sensor frames (docs/can.md, can/ivpf.dbc).
//
// Per drive (node n = 1..6), one frame each way per cycle:
//   RPDO1 0x200+n, 6 bytes: controlword 0x6040 (u16) | target velocity 0x60FF (i32, 1 urad/s)
//   TPDO1 0x180+n, 8 bytes: statusword 0x6041 (u16) | position actual 0x6064 (i32, 1 urad)
//                           | velocity actual 0x2100 (i16, 0.1 mrad/s), sent on every SYNC
// Obstacle sensor, slot s = 0..15. COB-IDs 0x680-0x6C0: outside every range of CiA 301's
// predefined connection set (PDOs 0x180-0x57F, SDO 0x580-0x67F, restricted 0x6E0-0x6FF, NMT error
// control 0x700-0x77F), so no drive's default PDO can collide with them:
//   0x680+s pose:      id u8 | shape u8 | x,y,z i16 (mm)                      8 bytes
//   0x690+s velocity:  id u8 | seq u8 | vx,vy,vz i16 (mm/s)                   8 bytes
//   0x6A0+s size:      id u8 | seq u8 | s0,s1,s2 u16 (0.1 mm)                 8 bytes
//   0x6B0+s orient.:   qw,qx,qy,qz i16 (1/32767), capsule and box only        8 bytes
//   0x6C0  list end:   seq u8 | count u8 | sensor time u32 (ms)               8 bytes
//                      | age u16 (0.1 ms: capture to sending; 0xFFFF: 6.5535 s or more)
//          Protocol v2. A v1 sensor's list end (6 bytes, no age) is refused and counted by name.
#include <cstdint>

#include "can/protocol/canopen.hpp"
#include "can/protocol/frame.hpp"
#include "hal/obstacle_feed.hpp"

namespace can::co {

// The units of the default factor group (can::co::FactorGroup{}; a drive configured otherwise has its own).
inline constexpr double kPositionUnitRad = 9.587379924285258e-07;  // 0x6064: 2 pi / (65536 x 100) rad
inline constexpr double kVelocityUnitRadS = 1e-6;      // 0x60FF: 1 urad/s per increment
inline constexpr double kVelocity16UnitRadS = 1e-4;    // 0x2100: 0.1 mrad/s per increment

inline constexpr std::uint8_t kRpdo1Len = 6;
inline constexpr std::uint8_t kTpdo1Len = 8;

// Scaling with saturation. Non-finite input gives 0 and sets `ok` false.
std::int32_t to_i32(double v, double unit, bool& ok) noexcept;
std::int16_t to_i16(double v, double unit, bool& ok) noexcept;
std::uint16_t to_u16(double v, double unit, bool& ok) noexcept;

struct Rpdo1 {
  std::uint16_t controlword;
  std::int32_t target_velocity;  // urad/s
};
struct Tpdo1 {
  std::uint16_t statusword;
  std::int32_t position;         // urad
  std::int16_t velocity;         // 0.1 mrad/s
};
Frame encode_rpdo1(std::uint8_t node, const Rpdo1& p) noexcept;
co::Status decode_rpdo1(const Frame& f, std::uint8_t& node, Rpdo1& out) noexcept;
Frame encode_tpdo1(std::uint8_t node, const Tpdo1& p) noexcept;
co::Status decode_tpdo1(const Frame& f, std::uint8_t& node, Tpdo1& out) noexcept;

// The mapping from standard objects only (a drive without 0x2100, docs/can.md "Feedback"):
//   TPDO1 0x180+n, 6 bytes: statusword 0x6041 (u16) | position actual 0x6064 (i32)
//   TPDO2 0x280+n, 4 or 6 bytes: velocity actual 0x606C (i32) [| error code 0x603F (u16)]
// The RPDO1 layout is the same in every mode: controlword | one i32 (0x60FF, 0x607A or 0x60C1:01).
inline constexpr std::uint8_t kTpdo1StandardLen = 6;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
struct Tpdo2 {
  std::int32_t velocity;    // 0x606C, in the drive's velocity unit
  std::uint16_t error_code; // 0x603F (0 when not mapped)
  bool has_error_code;
};
Frame encode_tpdo1_standard(std::uint8_t node, std::uint16_t statusword, std::int32_t position) noexcept;
co::Status decode_tpdo1_standard(const Frame& f, std::uint8_t& node, Tpdo1& out) noexcept;  // velocity 0
Frame encode_tpdo2(std::uint8_t node, const Tpdo2& p) noexcept;
co::Status decode_tpdo2(const Frame& f, std::uint8_t& node, Tpdo2& out) noexcept;

// --- obstacle sensor ---------------------------------------------------------------------------
inline constexpr std::uint32_t kObstaclePoseBase = 0x680;
inline constexpr std::uint32_t kObstacleVelocityBase = 0x690;
inline constexpr std::uint32_t kObstacleSizeBase = 0x6A0;
inline constexpr std::uint32_t kObstacleOrientationBase = 0x6B0;
inline constexpr std::uint32_t kObstacleEndId = 0x6C0;
static_assert(kObstacleEndId == kObstacleOrientationBase + 16, "the list end follows the last orientation slot");
static_assert((kObstaclePoseBase & 0x3FU) == 0, "the slot frames are one 64-ID block (one socket filter)");
inline constexpr double kObstaclePositionUnitM = 1e-3;
inline constexpr double kObstacleVelocityUnitMS = 1e-3;
inline constexpr double kObstacleSizeUnitM = 1e-4;
inline constexpr double kQuaternionUnit = 1.0 / 32767.0;

// Frames of one obstacle in slot `slot` of publication `seq`: 3 (sphere) or 4 (capsule, box).
// Returns the number written to `out` (0 when slot is out of range or the obstacle holds
// non-finite numbers, which are never put on the bus).
int encode_obstacle(int slot, std::uint8_t seq, const hal::Obstacle& o, Frame (&out)[4]) noexcept;
inline constexpr std::uint8_t kObstacleEndLen = 8;    // protocol v2
inline constexpr std::uint8_t kObstacleEndLenV1 = 6;  // protocol v1: refused
inline constexpr double kObstacleAgeUnitS = 1e-4;
inline constexpr std::uint16_t kObstacleAgeMax = 0xFFFF;
// `age_us`: the list's age when sent (capture to sending, us), saturated at kObstacleAgeMax units.
Frame encode_obstacle_end(std::uint8_t seq, std::uint8_t count, std::uint32_t sensor_ms, std::uint64_t age_us = 0) noexcept;

// Assembles obstacle frames into lists. Feed every frame; a list is published into `latest()` at
// each end frame whose slots 0..count-1 all arrived complete with the same sequence number.
class ObstacleAssembler {
 public:
  // Returns true when the frame belonged to the sensor (whether or not it was valid).
  bool on_frame(const Frame& f, std::uint64_t now_us) noexcept;
  [[nodiscard]] const hal::ObstacleList& latest() const noexcept { return latest_; }
  [[nodiscard]] std::uint32_t errors() const noexcept { return errors_; }
  // List ends of protocol v1 (6 bytes, no capture age) seen: an old sensor, refused.
  [[nodiscard]] std::uint32_t v1_list_ends() const noexcept { return v1_list_ends_; }

 private:
  static constexpr std::uint8_t kPose = 1, kVel = 2, kSize = 4, kOrient = 8;
  struct Slot {
    hal::Obstacle o;
    std::uint8_t seq = 0;
    std::uint8_t have = 0;
  };
  std::array<Slot, hal::kMaxObstacles> slots_{};
  hal::ObstacleList latest_{};
  std::uint32_t errors_ = 0;
  std::uint32_t v1_list_ends_ = 0;
};

}  // namespace can::co
