#pragma once
// The CiA 402 master: one Cia402Drive per drive, and a BusMaster that owns six of them, produces
// SYNC and the master's heartbeat, and assembles obstacle lists. Protocol logic only: time comes in
// as an argument (process(now_us)), frames go out through a FrameSink, so every timeout is tested
// without sleeping and without a kernel. No heap, noexcept throughout.
#include <array>
#include <cstdint>

#include "can/protocol/canopen.hpp"
#include "can/protocol/cia402.hpp"
#include "can/protocol/frame.hpp"
#include "can/protocol/mapping.hpp"
#include "hal/joint_bus.hpp"
#include "hal/obstacle_feed.hpp"

namespace can::master {

// How a drive's units are set at bring-up: written by the master, or read from the drive.
enum class UnitsPolicy : std::uint8_t { kConfigure, kRead };
const char* to_string(UnitsPolicy p) noexcept;

// The CiA 402 modes the master drives a joint in (0x6060), best first: cyclic synchronous velocity,
// cyclic synchronous position (the master integrates the velocity command into 0x607A every SYNC),
// interpolated position (the same into 0x60C1:01), profile velocity (0x60FF, no SYNC timing).
enum class OperatingMode : std::int8_t {
  kProfileVelocity = 3,
  kInterpolatedPosition = 7,
  kCyclicSyncPosition = 8,
  kCyclicSyncVelocity = 9,
};
const char* to_string(OperatingMode m) noexcept;       // "cyclic synchronous velocity (9)"
std::uint32_t supported_mode_bit(OperatingMode m) noexcept;  // its bit in 0x6502
std::uint16_t mode_target(OperatingMode m) noexcept;   // the object RPDO1 carries: 0x60FF, 0x607A, 0x60C1
bool position_mode(OperatingMode m) noexcept;          // CSP, IP: the master sends a position set-point

// What the master does with an object the drive may not have (chosen from its EDS/DCF): write it,
// read it and compare (read-only), or leave it (absent; a note in the plan).
enum class ObjectUse : std::uint8_t { kWrite, kCheck, kSkip };
const char* to_string(ObjectUse u) noexcept;
// The optional objects of the configuration.
enum class Optional : std::uint8_t {
  kCyclePeriod,          // 0x1006 = SYNC period
  kErrorBehaviour,       // 0x1029:1
  kQuickStopOption,      // 0x605A
  kAbortConnection,      // 0x6007
  kConsumerHeartbeat,    // 0x1016:1 (the drive watches the master)
  kEmcyCobId,            // 0x1014 = 0x80 + node (checked, never written)
  kInterpolationPeriod,  // 0x60C2:1 (mantissa)
  kInterpolationIndex,   // 0x60C2:2 (power of ten)
  kFollowingWindow,      // 0x6065 (cyclic synchronous position)
  kProductCode,          // 0x1018:2 (read; compared when product_code is given)
  kSiUnitPosition,       // 0x60A8 (CiA 402-2 v4) = increments (checked, never written)
  kCount,
};
inline constexpr int kOptionalObjects = static_cast<int>(Optional::kCount);
// 0x60A8 SI unit position as the master reads 0x6064: encoder increments ("inc", CiA 303-2 unit
// 0xB5, no prefix), counted through the factor group (docs/can.md, "Units").
inline constexpr std::uint32_t kSiUnitPositionIncrements = 0x00B50000;

// Where the velocity feedback comes from: the project's 16-bit 0x2100 in TPDO1 (one 8-byte TPDO
// per drive, the shipped EDS), or the standard 0x606C in TPDO2 (with 0x603F when mappable).
enum class VelocityFeedback : std::uint8_t { kVelocity16, kVelocityActual };

// A value a DCF configures (ParameterValue) for an object the master does not set itself.
struct ParameterWrite {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 0;
  std::uint32_t value = 0;
};
inline constexpr int kMaxParameterWrites = 16;
// What the master needs of those units: position at least 1e-4 rad per increment and a range of
// +-64 rad; 0x2100 at least 1e-3 rad/s per increment and a range of +-1 rad/s (the J2N6S200's
// fastest joint is 0.84 rad/s). False with the object at fault (0x608F/0x6091 sub 0 for the
// position ratio as a whole, 0x60A9) and a static text saying why.
bool check_units(const co::FactorGroup& f, co::DriveUnits& out, std::uint16_t& index, const char*& why) noexcept;
// The same for a drive whose velocity feedback is `v` (kVelocityActual: 0x606C, i32, at least
// 1e-3 rad/s per increment and +-1 rad/s of range, instead of 0x2100's).
bool check_units(const co::FactorGroup& f, VelocityFeedback v, co::DriveUnits& out, std::uint16_t& index,
                 const char*& why) noexcept;

// What the master does with a drive it finds in Fault at start-up (docs/can.md, "Start-up
// faults"): the HAL's policy (hal::StartupFaultReset); a fault not reset fails the bring-up with
// its code and name.
using StartupFaultReset = hal::StartupFaultReset;
// True for the error codes a drive records when its master goes away (CiA 301 / 402): 0x8100
// communication, 0x8120 error passive (nobody acknowledges), 0x8130 heartbeat or life guard,
// 0x8140 recovered from bus-off, 0x8250 RPDO timeout. Not 0x8110 (overrun), 0x8150 (CAN-ID
// collision), the PDO length errors (a configuration mismatch) or any other class.
bool is_connection_loss(std::uint16_t code) noexcept;
// Whether `p` resets a Fault whose code is `code` (0: the drive gave none).
bool resets(StartupFaultReset p, std::uint16_t code) noexcept;

struct DriveConfig {
  std::uint8_t node = 1;
  std::uint8_t master_node = 0x7F;              // the node id the master's heartbeat uses
  std::uint32_t cycle_us = 4000;                // written to the drive's 0x1006 and 0x60C2 (SYNC period)
  std::uint16_t producer_heartbeat_ms = 100;    // written to the drive's 0x1017
  std::uint16_t consumer_heartbeat_ms = 150;    // the drive's watch on the master (0x1016:1)
  std::uint32_t heartbeat_timeout_us = 300000;  // the master's watch on the drive
  std::uint32_t feedback_timeout_us = 20000;    // a TPDO older than this is not fresh
  std::uint32_t sdo_timeout_us = 50000;
  std::uint8_t sdo_retries = 2;
  std::uint32_t boot_timeout_us = 500000;       // wait for boot-up after reset communication
  std::uint8_t boot_retries = 3;
  std::uint16_t frozen_cycles = 25;             // position unchanged while commanded to move
  // Identity (0x1000, 0x1018): the device profile must be 402; vendor and product are checked when
  // non-zero.
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  // Reactions (CiA 402 / CiA 301), written before NMT start.
  std::int16_t quick_stop_option = 2;           // 0x605A: 2 = quick-stop ramp, then switch on disabled
  std::int16_t abort_connection_option = 1;     // 0x6007: 1 = fault on a lost connection
  std::uint8_t error_behaviour = 0;             // 0x1029:1: 0 = pre-operational on a communication error
  // Units (CiA 402 factor group, docs/can.md "Units"): kConfigure writes `factor` to 0x608F, 0x6091
  // and 0x60A9 before NMT start; kRead uploads them and converts with what the drive has (and
  // compares the ones whose bit is set in `factor_expected`: bit 0 = 0x608F:1 .. bit 4 = 0x60A9).
  UnitsPolicy units = UnitsPolicy::kConfigure;
  co::FactorGroup factor{};
  std::uint8_t factor_expected = 0;
  double frozen_min_speed_rad_s = 0.01;         // commanded speed below which a still joint is plausible
  // What the drive's EDS allows (can::config::plan_drive; the defaults are the shipped EDS's):
  OperatingMode mode = OperatingMode::kCyclicSyncVelocity;
  VelocityFeedback velocity_feedback = VelocityFeedback::kVelocity16;
  std::array<ObjectUse, kOptionalObjects> optional{ObjectUse::kWrite, ObjectUse::kWrite, ObjectUse::kWrite,
                                                   ObjectUse::kWrite, ObjectUse::kWrite, ObjectUse::kCheck,
                                                   ObjectUse::kWrite, ObjectUse::kWrite, ObjectUse::kSkip,
                                                   ObjectUse::kCheck, ObjectUse::kSkip};
  // Per factor-group object (0x608F:1, :2, 0x6091:1, :2, 0x60A9): kWrite = writable (written when
  // configuring, read when reading), kCheck = read-only (read), kSkip = absent (`factor` holds the
  // drive's value, from the bus file).
  std::array<ObjectUse, 5> factor_use{ObjectUse::kWrite, ObjectUse::kWrite, ObjectUse::kWrite, ObjectUse::kWrite,
                                      ObjectUse::kWrite};
  std::uint8_t rpdos = 4;                       // PDO communication objects the drive has (0x1400.., 0x1800..)
  std::uint8_t tpdos = 4;
  bool error_code_feedback = false;             // 0x603F in TPDO2 (kVelocityActual)
  std::uint32_t following_window = 0;           // 0x6065 in position increments (CSP; 0: from following_error_rad)
  double following_error_rad = 0.05;            // the master's own supervision in CSP/IP: set-point vs actual
  double setpoint_accel_rad_s2 = 0.0;           // CSP/IP: the set-point's speed changes by at most this per
                                                // second, so a drive of that acceleration follows it (0: steps)
  std::array<ParameterWrite, kMaxParameterWrites> parameters{};  // a DCF's values, written after identity
  int parameter_count = 0;
  StartupFaultReset startup_fault_reset = StartupFaultReset::kCommunication;
  std::uint8_t fault_reset_tpdos = 10;          // TPDOs still in Fault after the reset: bring-up failed
};

// One step of the configuration a master performs over SDO before NMT start (CiA 301 / 402).
enum class StepCheck : std::uint8_t {
  kNone,     // download, or an upload only read
  kEqual,    // upload must equal `value`
  kLow16,    // upload's low 16 bits must equal `value` (device profile in 0x1000)
  kAllBits,  // upload must have every bit of `value` set (0x6502 supported modes)
};
// Factor-group uploads keep their value (ConfigStep::capture 1..5 = 0x608F:1, 0x608F:2, 0x6091:1,
// 0x6091:2, 0x60A9); the units are computed from them when the configuration ends.
inline constexpr int kFactorObjects = 5;
struct ConfigStep {
  co::SdoKind kind;  // kDownloadRequest or kUploadRequest
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;  // to write, or what the check compares with
  std::uint8_t size;    // bytes written (downloads)
  StepCheck check;
  std::uint8_t capture;  // 0, or 1..kFactorObjects: keep the uploaded value (factor group)
};
inline constexpr int kMaxConfigSteps = 80;
struct ConfigPlan {
  std::array<ConfigStep, kMaxConfigSteps> steps{};
  int count = 0;
  bool ok = true;  // false: the configuration cannot be expressed (e.g. 0x60C2 for this cycle time)
};
// The whole configuration of one drive, in order: identity, supported modes, PDOs (each used one
// disabled, cleared, mapped, counted, given its transmission type and enabled; every unused one
// disabled), mode 9, interpolation period and cycle period, reactions, heartbeats, mode check.
ConfigPlan make_config_plan(const DriveConfig& cfg) noexcept;
// 0x60C2: period = value * 10^index s. False when us cannot be written with a u8 mantissa.
bool interpolation_period(std::uint32_t us, std::uint8_t& value, std::int8_t& index) noexcept;

// Why a bring-up failed: which node, which step and object, and the SDO abort code.
struct BringUpError {
  enum class Kind : std::uint8_t {
    kNone,
    kNoBootUp,        // no boot-up after reset communication (all retries)
    kSdoTimeout,      // no SDO response (all retries); abort 0x05040000 sent
    kSdoAbort,        // the drive aborted the transfer; `abort_code` is its code
    kBadResponse,     // a malformed or wrong-kind SDO response
    kCheckFailed,     // an upload did not hold the expected value (`got` vs `want`)
    kNoOperational,   // no heartbeat "operational" after NMT start (all retries)
    kBadConfig,       // the configuration cannot be expressed for this drive
    kUnitsMismatch,   // the factor group read is not the expected one, or gives units the master cannot use
    kFollowingError,  // CSP/IP: the position set-point and the actual position apart by more than allowed
    kFaultNotReset,   // in Fault at start-up with a code the policy does not reset (`got` = code, `want` = policy)
    kFaultPersists,   // still in Fault after the start-up fault reset (`got` = code)
  };
  Kind kind = Kind::kNone;
  std::uint8_t node = 0;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t abort_code = 0;
  std::uint32_t got = 0;
  std::uint32_t want = 0;
  const char* detail = nullptr;  // kUnitsMismatch: why (static text)
};
const char* to_string(BringUpError::Kind k) noexcept;
// "node 3: SDO abort on 0x1600:01: 0x06040041 (object cannot be mapped to the PDO)"; returns the length.
int format(const BringUpError& e, char* buf, std::size_t n) noexcept;

// Why a configured drive is not under the master's control any more (DriveState::kLost): the HAL's
// hal::LinkLoss, so the firmware gets the cause with the feedback (JointFeedback::link);
// kSecondMaster is the BusMaster's, the others the drive's own. to_string: hal::to_string.
using LinkFault = hal::LinkLoss;

// One EMCY as kept in a drive's history; `repeats` counts identical codes that followed it.
struct EmcyRecord {
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;
  std::uint16_t repeats = 0;
  std::uint64_t t_us = 0;
};
inline constexpr int kEmcyHistory = 8;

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
  std::uint32_t emcy_resets = 0;         // EMCY 0x0000 (error reset / no error): not an error
  std::uint32_t link_faults = 0;         // transitions into a LinkFault other than the timeout
  std::uint32_t bring_ups = 0;           // start() calls (first bring-up and every re-bring-up)
  std::uint32_t following_errors = 0;    // CSP/IP: set-point and actual position too far apart
  std::uint32_t rollbacks = 0;           // reset communication sent after a configuration that failed part-way
};

class Cia402Drive {
 public:
  explicit Cia402Drive(const DriveConfig& cfg = {}) noexcept;

  // Begins (or restarts) the bring-up: reset communication, configuration, NMT start.
  void start(std::uint64_t now_us) noexcept;
  // Feeds a received frame; returns true when it was this drive's.
  bool on_frame(const co::Frame& f, std::uint64_t now_us) noexcept;
  // One cycle: timeouts, the SDO client, NMT, and the RPDO1 (when running).
  void process(std::uint64_t now_us, co::FrameSink& out) noexcept;

  void set_target_velocity(double rad_s) noexcept;  // non-finite: 0 and counted
  void request(hal::DriveRequest r) noexcept;

  [[nodiscard]] const DriveConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] DrivePhase phase() const noexcept { return phase_; }
  [[nodiscard]] hal::JointFeedback feedback(std::uint64_t now_us) const noexcept;
  [[nodiscard]] hal::DriveState state() const noexcept;
  [[nodiscard]] const DriveCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint32_t last_abort() const noexcept { return last_abort_; }
  [[nodiscard]] std::uint16_t last_emcy() const noexcept { return last_emcy_; }
  [[nodiscard]] const BringUpError& bring_up_error() const noexcept { return error_; }
  // The Fault found at start-up (after the last bring-up): its code (0x603F, else 0x1003:1; 0 when
  // the drive gives none) and whether the master reset it. found false: the drive was not in Fault.
  struct StartupFault {
    bool found = false;
    bool reset = false;
    std::uint16_t code = 0;
    std::uint16_t statusword = 0;
  };
  [[nodiscard]] const StartupFault& startup_fault() const noexcept { return startup_fault_; }
  // EMCY history, newest first (i < emcy_count(), at most kEmcyHistory kept).
  [[nodiscard]] int emcy_count() const noexcept;
  [[nodiscard]] const EmcyRecord& emcy(int i) const noexcept;
  [[nodiscard]] LinkFault link_fault() const noexcept { return lost_ ? LinkFault::kHeartbeatTimeout : link_; }
  [[nodiscard]] co::NmtState nmt_state() const noexcept { return nmt_state_; }
  [[nodiscard]] const ConfigPlan& plan() const noexcept { return plan_; }
  // The units in use: the configured factor group's, or (kRead) the drive's once configured.
  [[nodiscard]] const co::DriveUnits& units() const noexcept { return units_; }
  [[nodiscard]] int config_step() const noexcept { return sdo_index_; }
  [[nodiscard]] bool lost() const noexcept { return lost_ || link_ != LinkFault::kNone; }
  [[nodiscard]] bool feedback_frozen() const noexcept { return frozen_; }
  [[nodiscard]] std::uint16_t last_controlword() const noexcept { return controlword_; }
  // True while a reply is due (SDO response, boot-up, operational heartbeat, TPDO after SYNC).
  [[nodiscard]] bool awaiting_reply() const noexcept;
  [[nodiscard]] bool following_fault() const noexcept { return following_fault_; }
  [[nodiscard]] double setpoint() const noexcept { return setpoint_; }
  // Called by the bus master when it sends SYNC.
  void note_sync(std::uint64_t now_us) noexcept;

 private:
  enum class Goal : std::uint8_t { kDisabled, kEnabled, kQuickStop };
  // The start-up check of the drive's state (startup_fault.cpp): decided at the first TPDO after a
  // bring-up; a drive in Fault has its error code read (0x603F, then 0x1003:1) and is reset or
  // refused. The drive's state reads kUnknown until the check is done.
  enum class StartCheck : std::uint8_t { kPending, kErrorCode, kHistory, kResetting, kDone };
  void start_check_tpdo(std::uint16_t statusword) noexcept;           // a TPDO while checking
  void start_check_sdo(const co::Sdo& s) noexcept;                    // the answer to its upload
  void start_check_process(std::uint64_t now_us, co::FrameSink& out) noexcept;  // uploads, timeouts
  void start_check_decide(std::uint16_t code) noexcept;
  bool send(co::FrameSink& out, const co::Frame& f) noexcept;
  void on_sdo(const co::Sdo& s, std::uint64_t now_us) noexcept;
  void on_emcy(const co::Emcy& e, std::uint64_t now_us) noexcept;
  void fail(BringUpError::Kind k, std::uint32_t abort_code, std::uint32_t got = 0, std::uint32_t want = 0) noexcept;
  void set_link(LinkFault f) noexcept;
  bool finish_units() noexcept;  // kRead: units from the uploaded factor group; false: failed
  std::uint16_t next_controlword() noexcept;
  std::int32_t position_setpoint(bool drive_it) noexcept;  // CSP/IP
  double feedback_velocity() const noexcept;                // rad/s, from the TPDO's velocity object

  // Ordered by size (clang-analyzer's optimal order: 7 padding bytes instead of 39).
  std::uint64_t phase_since_us_ = 0;
  std::uint64_t sdo_sent_us_ = 0;
  std::uint64_t tpdo_us_ = 0;
  std::uint64_t heartbeat_us_ = 0;
  co::DriveUnits units_{};
  BringUpError error_{};
  DriveConfig cfg_;
  std::array<EmcyRecord, kEmcyHistory> emcy_hist_{};
  int emcy_head_ = 0;   // index of the newest record
  int emcy_n_ = 0;
  int tries_ = 0;
  int sdo_index_ = 0;
  std::uint32_t last_abort_ = 0;
  std::int32_t position_ = 0;
  int frozen_count_ = 0;
  std::int32_t sent_target_ = 0;
  std::int32_t target_ = 0;
  std::array<std::uint32_t, kFactorObjects> factor_read_{};
  DriveCounters counters_{};
  ConfigPlan plan_{};
  std::uint16_t statusword_ = 0;
  std::int16_t velocity_ = 0;
  std::int32_t velocity32_ = 0;   // 0x606C (kVelocityActual)
  double target_rad_s_ = 0.0;     // the command, for the position modes' integration
  double sent_rad_s_ = 0.0;       // the command last sent (0 when not driven)
  double setpoint_ = 0.0;         // CSP/IP: position set-point in increments
  double setpoint_rad_s_ = 0.0;   // CSP/IP: the set-point's speed, ramped towards the command
  bool tpdo2_due_ = false;
  bool driven_ = false;           // CSP/IP: the set-point was integrated last SYNC
  bool following_fault_ = false;  // latched until a fault reset
  bool rollback_pending_ = false; // reset communication owed after a failed configuration
  std::uint16_t last_emcy_ = 0;
  std::uint16_t controlword_ = 0;
  LinkFault link_ = LinkFault::kNone;
  bool rebring_up_ = false;  // a fault reset asked for a new bring-up (link fault, failed)
  DrivePhase phase_ = DrivePhase::kIdle;
  Goal goal_ = Goal::kDisabled;
  bool fault_reset_pending_ = false;
  bool send_pending_ = false;  // a frame of the current phase still has to go out
  bool sdo_outstanding_ = false;
  bool was_fresh_ = false;
  bool tpdo_due_ = false;
  bool frozen_ = false;
  bool heartbeat_seen_ = false;
  co::NmtState nmt_state_ = co::NmtState::kBootUp;
  bool lost_ = false;
  StartCheck check_ = StartCheck::kPending;
  std::uint8_t check_tries_ = 0;
  std::uint8_t fault_tpdos_ = 0;
  StartupFault startup_fault_{};
};

// What the CAN controller reports (SocketCAN error frames), as the master acts on it.
enum class BusEvent : std::uint8_t {
  kErrorPassive,  // CAN_ERR_CRTL_RX/TX_PASSIVE
  kErrorActive,   // CAN_ERR_CRTL_ACTIVE: back to error active (e.g. the drives powered up)
  kBusOff,        // CAN_ERR_BUSOFF
  kRestarted,     // CAN_ERR_RESTARTED: the controller left bus-off; every drive is brought up again
};
struct BusStatus {
  bool bus_off = false;
  bool error_passive = false;
  std::uint32_t restarts = 0;          // bus-off restarts, each followed by a full bring-up
  std::uint32_t passive_episodes = 0;  // error-passive entries (each cleared by error active)
  bool second_master = false;          // latched: a SYNC, NMT or master heartbeat we did not send
  std::uint32_t second_master_id = 0;  // the COB-ID that gave it away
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
  void on_frame(const co::Frame& f, std::uint64_t now_us) noexcept;
  void on_bus_event(BusEvent e, std::uint64_t now_us) noexcept;
  [[nodiscard]] const BusStatus& bus_status() const noexcept { return status_; }
  // The cycle's phases (CANopenNode's CO_process_SYNC / _RPDO / _TPDO), over one injected sink:
  //   send_sync      SYNC, when any drive runs; marks the TPDOs as due. Returns true when sent.
  //   on_frame       every received frame, with its time (above)
  //   send_commands  each drive's process() (bring-up steps, RPDO1 with the targets of write()),
  //                  then the master's heartbeat when due
  bool send_sync(std::uint64_t now_us, co::FrameSink& out) noexcept;
  void send_commands(std::uint64_t now_us, co::FrameSink& out) noexcept;
  // One cycle in the order of the tests and the in-memory runs: send_commands, then send_sync.
  void cycle(std::uint64_t now_us, co::FrameSink& out) noexcept;
  [[nodiscard]] bool any_running() const noexcept;
  [[nodiscard]] bool any_failed() const noexcept;
  // True while a running drive still owes its TPDO for the last SYNC.
  [[nodiscard]] bool awaiting_feedback() const noexcept;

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
  // Obstacle list ends of sensor protocol v1 (no capture age) refused so far.
  [[nodiscard]] std::uint32_t sensor_v1_list_ends() const noexcept { return obstacles_.v1_list_ends(); }
  [[nodiscard]] const BusConfig& config() const noexcept { return cfg_; }

 private:
  void send_heartbeat_when_due(std::uint64_t now_us, co::FrameSink& out) noexcept;  // master_heartbeat_ms

  BusConfig cfg_;
  std::array<Cia402Drive, hal::kJoints> drives_;
  co::ObstacleAssembler obstacles_;
  std::uint64_t now_us_ = 0;
  std::uint64_t last_heartbeat_us_ = 0;
  bool heartbeat_sent_ = false;
  std::uint32_t unknown_frames_ = 0;
  std::uint32_t rejected_commands_ = 0;
  std::uint32_t send_failures_ = 0;
  BusStatus status_{};
};

}  // namespace can::master
