#pragma once
// The CiA 402 master: one Cia402Drive per drive, and a BusMaster that owns six of them, produces
// SYNC and the master's heartbeat, and assembles obstacle lists. Protocol logic only: time comes in
// as an argument (process(now_us)), frames go out through a FrameSink, so every timeout is tested
// without sleeping and without a kernel. No heap, noexcept throughout.
#include <array>
#include <cstdint>

#include "can/canopen.hpp"
#include "can/cia402.hpp"
#include "can/frame.hpp"
#include "can/mapping.hpp"
#include "hal/joint_bus.hpp"
#include "hal/obstacle_feed.hpp"

namespace can {

struct DriveConfig {
  std::uint8_t node = 1;
  std::uint8_t master_node = 0x7F;              // the node id the master's heartbeat uses
  std::uint32_t cycle_us = 4000;                // written to the drive's 0x1006 (SYNC period)
  std::uint16_t producer_heartbeat_ms = 100;    // written to the drive's 0x1017
  std::uint16_t consumer_heartbeat_ms = 150;    // the drive's watch on the master (0x1016:1)
  std::uint32_t heartbeat_timeout_us = 300000;  // the master's watch on the drive
  std::uint32_t feedback_timeout_us = 20000;    // a TPDO older than this is not fresh
  std::uint32_t sdo_timeout_us = 50000;
  std::uint8_t sdo_retries = 2;
  std::uint32_t boot_timeout_us = 500000;       // wait for boot-up after reset communication
  std::uint8_t boot_retries = 3;
  std::uint16_t frozen_cycles = 25;             // position unchanged while commanded to move
  std::int32_t frozen_min_target = 10000;       // urad/s: below this a still joint is plausible
};

enum class DrivePhase : std::uint8_t {
  kIdle,         // not started
  kResetting,    // NMT reset communication sent, waiting for boot-up
  kConfiguring,  // SDO configuration
  kStarting,     // NMT start sent, waiting for heartbeat "operational"
  kRunning,      // PDOs flow; the CiA 402 state machine is driven by controlwords
  kFailed,       // configuration failed (SDO abort or timeout, no boot-up)
};
const char* to_string(DrivePhase p) noexcept;

struct DriveCounters {
  std::uint32_t bad_frames = 0;          // malformed frames from this node
  std::uint32_t emcy = 0;                // EMCY messages received
  std::uint32_t heartbeat_timeouts = 0;
  std::uint32_t feedback_timeouts = 0;   // transitions fresh -> stale
  std::uint32_t sdo_timeouts = 0;        // single attempts that timed out
  std::uint32_t unexpected_bootups = 0;  // the drive reset itself while configured
  std::uint32_t send_failures = 0;       // frames the sink refused
  std::uint32_t rejected_commands = 0;   // non-finite target velocities (sent as 0)
  std::uint32_t unexpected_sdo = 0;      // SDO responses nobody asked for
  std::uint32_t frozen_feedback = 0;     // position stuck while commanded to move
};

class Cia402Drive {
 public:
  explicit Cia402Drive(const DriveConfig& cfg = {}) noexcept : cfg_{cfg} {}

  // Begins (or restarts) the bring-up: reset communication, configuration, NMT start.
  void start(std::uint64_t now_us) noexcept;
  // Feeds a received frame; returns true when it was this drive's.
  bool on_frame(const Frame& f, std::uint64_t now_us) noexcept;
  // One cycle: timeouts, the SDO client, NMT, and the RPDO1 (when running).
  void process(std::uint64_t now_us, FrameSink& out) noexcept;

  void set_target_velocity(double rad_s) noexcept;  // non-finite: 0 and counted
  void request(hal::DriveRequest r) noexcept;

  [[nodiscard]] const DriveConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] DrivePhase phase() const noexcept { return phase_; }
  [[nodiscard]] hal::JointFeedback feedback(std::uint64_t now_us) const noexcept;
  [[nodiscard]] hal::DriveState state() const noexcept;
  [[nodiscard]] const DriveCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint32_t last_abort() const noexcept { return last_abort_; }
  [[nodiscard]] std::uint16_t last_emcy() const noexcept { return last_emcy_; }
  [[nodiscard]] bool lost() const noexcept { return lost_; }
  [[nodiscard]] bool feedback_frozen() const noexcept { return frozen_; }
  [[nodiscard]] std::uint16_t last_controlword() const noexcept { return controlword_; }
  // True while a reply is due (SDO response, boot-up, operational heartbeat, TPDO after SYNC).
  [[nodiscard]] bool awaiting_reply() const noexcept;
  // Called by the bus master when it sends SYNC.
  void note_sync(std::uint64_t now_us) noexcept;

 private:
  enum class Goal : std::uint8_t { kDisabled, kEnabled, kQuickStop };
  struct SdoStep {
    co::SdoKind kind;
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint32_t value;  // to write, or expected on upload
    std::uint8_t size;
  };
  static constexpr int kSteps = 5;
  [[nodiscard]] SdoStep step(int i) const noexcept;
  bool send(FrameSink& out, const Frame& f) noexcept;
  void on_sdo(const co::Sdo& s, std::uint64_t now_us) noexcept;
  std::uint16_t next_controlword() noexcept;

  DriveConfig cfg_;
  DrivePhase phase_ = DrivePhase::kIdle;
  Goal goal_ = Goal::kDisabled;
  bool fault_reset_pending_ = false;
  std::uint64_t phase_since_us_ = 0;
  int tries_ = 0;
  bool send_pending_ = false;  // a frame of the current phase still has to go out

  int sdo_index_ = 0;
  bool sdo_outstanding_ = false;
  std::uint64_t sdo_sent_us_ = 0;
  std::uint32_t last_abort_ = 0;

  std::uint16_t statusword_ = 0;
  std::int32_t position_ = 0;
  std::int16_t velocity_ = 0;
  std::uint64_t tpdo_us_ = 0;
  bool was_fresh_ = false;
  bool tpdo_due_ = false;
  int frozen_count_ = 0;
  bool frozen_ = false;
  std::int32_t sent_target_ = 0;

  std::uint64_t heartbeat_us_ = 0;
  bool heartbeat_seen_ = false;
  co::NmtState nmt_state_ = co::NmtState::kBootUp;
  bool lost_ = false;

  std::uint16_t last_emcy_ = 0;
  std::int32_t target_ = 0;
  std::uint16_t controlword_ = 0;
  DriveCounters counters_{};
};

struct BusConfig {
  std::uint32_t cycle_us = 4000;                // SYNC period (250 Hz default)
  std::uint16_t master_heartbeat_ms = 50;
  std::uint8_t master_node = 0x7F;
  std::array<DriveConfig, hal::kJoints> drives{};
};
BusConfig default_bus_config() noexcept;  // nodes 1..6

class BusMaster final : public hal::JointBus, public hal::ObstacleFeed {
 public:
  explicit BusMaster(const BusConfig& cfg = default_bus_config()) noexcept;

  void start(std::uint64_t now_us) noexcept;
  void on_frame(const Frame& f, std::uint64_t now_us) noexcept;
  // One cycle: each drive's process() (RPDOs), then SYNC when any drive runs, then the master's
  // heartbeat when due.
  void cycle(std::uint64_t now_us, FrameSink& out) noexcept;

  // hal::JointBus / hal::ObstacleFeed (feedback as of the last on_frame/cycle time).
  bool read(hal::JointBusFeedback& out) noexcept override;
  void write(const hal::JointCommand& cmd) noexcept override;
  void request(hal::DriveRequest r, int joint = -1) noexcept override;
  bool read(hal::ObstacleList& out) noexcept override;

  [[nodiscard]] Cia402Drive& drive(int j) noexcept { return drives_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] const Cia402Drive& drive(int j) const noexcept { return drives_[static_cast<std::size_t>(j)]; }
  [[nodiscard]] bool all_in(hal::DriveState s) const noexcept;
  [[nodiscard]] bool awaiting_reply() const noexcept;
  [[nodiscard]] std::uint32_t unknown_frames() const noexcept { return unknown_frames_; }
  [[nodiscard]] std::uint32_t error_count() const noexcept;
  [[nodiscard]] const BusConfig& config() const noexcept { return cfg_; }

 private:
  BusConfig cfg_;
  std::array<Cia402Drive, hal::kJoints> drives_;
  map::ObstacleAssembler obstacles_;
  std::uint64_t now_us_ = 0;
  std::uint64_t last_heartbeat_us_ = 0;
  bool heartbeat_sent_ = false;
  std::uint32_t unknown_frames_ = 0;
  std::uint32_t rejected_commands_ = 0;
  std::uint32_t send_failures_ = 0;
};

}  // namespace can
