#pragma once
// sim::DriveEmulator: one emulated CiA 402 drive on a CANopen bus (node 1..127). NMT slave with
// boot-up and heartbeat producer, expedited SDO server over a small object dictionary, the CiA 402
// power state machine (one transition per SYNC), cyclic synchronous velocity (mode 9) through a
// sim::JointPlant, TPDO1 on every SYNC, a consumer of the master's heartbeat, EMCY on limit
// violations and a lost master. Fault injection per drive. Time is an argument; frames go out
// through a can::FrameSink. sim::DriveBank holds the six of the arm.
#include <array>
#include <cstdint>

#include "can/canopen.hpp"
#include "can/frame.hpp"
#include "hal/joint_bus.hpp"
#include "sim/joint_plant.hpp"

namespace sim {

enum class DriveFault : std::uint8_t {
  kNone = 0,
  kSilent,          // stops answering anything (no heartbeat, no PDO, no SDO)
  kFault,           // goes to Fault now (EMCY 0x4210), once; fault reset works afterwards
  kCorruptPdo,      // TPDO1 sent with a wrong DLC (5 instead of 8)
  kFreezePosition,  // position actual stops updating (stuck encoder), velocity actual reads 0
};
const char* to_string(DriveFault f) noexcept;
bool parse_fault(const char* s, DriveFault& out) noexcept;

class DriveEmulator {
 public:
  DriveEmulator() noexcept = default;
  DriveEmulator(std::uint8_t node, const JointPlantLimits& limits, double q0) noexcept;

  // Power-on: boot-up message, pre-operational.
  void power_on(std::uint64_t now_us, can::FrameSink& out) noexcept;
  void on_frame(const can::Frame& f, std::uint64_t now_us, can::FrameSink& out) noexcept;
  // Timers: heartbeat producer, master-heartbeat consumer.
  void process(std::uint64_t now_us, can::FrameSink& out) noexcept;
  void inject(DriveFault f, std::uint64_t now_us, can::FrameSink& out) noexcept;

  [[nodiscard]] std::uint8_t node() const noexcept { return node_; }
  [[nodiscard]] can::co::NmtState nmt() const noexcept { return nmt_; }
  [[nodiscard]] hal::DriveState state() const noexcept { return state_; }
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] const JointPlant& plant() const noexcept { return plant_; }
  [[nodiscard]] DriveFault fault() const noexcept { return fault_; }
  [[nodiscard]] std::int8_t mode() const noexcept { return mode_; }
  [[nodiscard]] std::uint16_t error_code() const noexcept { return error_code_; }
  [[nodiscard]] std::uint32_t bad_frames() const noexcept { return bad_frames_; }
  [[nodiscard]] std::uint32_t syncs() const noexcept { return syncs_; }

 private:
  void on_sync(std::uint64_t now_us, can::FrameSink& out) noexcept;
  void on_sdo(const can::co::Sdo& s, can::FrameSink& out) noexcept;
  void on_nmt(can::co::NmtCommand c, std::uint64_t now_us, can::FrameSink& out) noexcept;
  void apply_controlword() noexcept;
  void enter_fault(std::uint16_t code, std::uint64_t now_us, can::FrameSink& out) noexcept;
  void emcy(std::uint16_t code, can::FrameSink& out) noexcept;
  void heartbeat(can::FrameSink& out) noexcept;
  void reset_communication() noexcept;

  std::uint8_t node_ = 1;
  JointPlant plant_{};
  can::co::NmtState nmt_ = can::co::NmtState::kBootUp;
  hal::DriveState state_ = hal::DriveState::kNotReadyToSwitchOn;
  std::uint16_t controlword_ = 0;
  std::uint16_t prev_controlword_ = 0;
  std::int32_t target_ = 0;  // urad/s
  std::int8_t mode_ = 0;
  std::uint16_t producer_ms_ = 0;
  std::uint32_t consumer_ = 0;  // 0x1016:1
  std::uint64_t last_hb_sent_us_ = 0;
  std::uint64_t master_hb_us_ = 0;
  bool master_seen_ = false;
  bool master_lost_ = false;
  std::uint64_t last_sync_us_ = 0;
  std::uint32_t cycle_us_ = 4000;  // 0x1006: the plant integrates over this per SYNC (CSV)
  std::uint16_t error_code_ = 0;
  bool speed_limited_ = false;
  DriveFault fault_ = DriveFault::kNone;
  std::int32_t frozen_position_ = 0;
  std::uint32_t bad_frames_ = 0;
  std::uint32_t syncs_ = 0;
};

class DriveBank {
 public:
  static constexpr int kDrives = hal::kJoints;
  // Nodes first_node..first_node+5 with the J2N6S200's limits, starting at the default pose.
  explicit DriveBank(std::uint8_t first_node = 1) noexcept;
  void power_on(std::uint64_t now_us, can::FrameSink& out) noexcept;
  void on_frame(const can::Frame& f, std::uint64_t now_us, can::FrameSink& out) noexcept;
  void process(std::uint64_t now_us, can::FrameSink& out) noexcept;
  // node 1..6 (relative to first_node), or 0 for all.
  bool inject(int node, DriveFault f, std::uint64_t now_us, can::FrameSink& out) noexcept;
  DriveEmulator& drive(int j) noexcept { return drives_[static_cast<std::size_t>(j)]; }
  const DriveEmulator& drive(int j) const noexcept { return drives_[static_cast<std::size_t>(j)]; }

 private:
  std::array<DriveEmulator, kDrives> drives_{};
};

}  // namespace sim
