#pragma once
// hal::JointBus: what the firmware needs from the six joint drives. Feedback in (position,
// velocity, drive state, freshness), commands out (target velocity), and the drive-level requests
// (enable, quick stop, fault reset, disable). Fixed-size, noexcept, no heap: every call is made
// from the control cycle. Lifecycle (configure/activate) is the backend's business, ros2_control
// style; the per-cycle pair is read() then write().
#include <array>
#include <cstdint>

namespace hal {

inline constexpr int kJoints = 6;

// The CiA 402 power state machine as the firmware sees it, plus the bus-level conditions a
// backend can detect (not yet configured, lost: no heartbeat/feedback).
enum class DriveState : std::uint8_t {
  kUnknown = 0,          // nothing heard yet / configuring
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kLost,                 // heartbeat or feedback timed out
};

const char* to_string(DriveState s) noexcept;

// Why a drive reads kLost, as far as the backend knows it.
enum class LinkLoss : std::uint8_t {
  kNone = 0,
  kHeartbeatTimeout,  // no heartbeat (or no sign of life) within the backend's window
  kPreOperational,    // its heartbeat says NMT pre-operational: PDOs stopped
  kStopped,           // its heartbeat says NMT stopped
  kNotRemote,         // CiA 402 statusword bit 9 clear: it does not take commands from the bus
  kSecondMaster,      // another master on the bus: nobody knows whose commands it follows
};
const char* to_string(LinkLoss l) noexcept;

// Which faults the backend resets when it finds a drive in Fault at start-up: those its own absence
// causes (lost heartbeat or life guarding, SYNC or RPDO timeout: kCommunication), every fault
// (kAll) or none (kNone). Any other is a refused start naming the fault.
enum class StartupFaultReset : std::uint8_t { kCommunication = 0, kAll, kNone };
const char* to_string(StartupFaultReset p) noexcept;  // "communication", "all", "none"
bool parse_startup_fault_reset(const char* s, StartupFaultReset& out) noexcept;

struct JointFeedback {
  double position_rad = 0.0;      // actuator angle (Kinova API angle)
  double velocity_rad_s = 0.0;
  DriveState state = DriveState::kUnknown;
  std::uint16_t statusword = 0;   // raw CiA 402 0x6041
  std::uint16_t last_emcy = 0;    // last EMCY error code (0: none since the last fault reset)
  LinkLoss link = LinkLoss::kNone;  // with state kLost: why (kNone when the backend cannot tell)
  std::uint64_t stamp_us = 0;     // monotonic time the feedback was received (0: never)
  bool fresh = false;             // received within the backend's freshness window
};

struct JointBusFeedback {
  std::array<JointFeedback, kJoints> joints{};
  std::uint64_t stamp_us = 0;     // time of this read()
  std::uint32_t error_count = 0;  // malformed frames, lost feedback, EMCYs, send retries (cumulative)
};

struct JointCommand {
  std::array<double, kJoints> velocity_rad_s{};  // target velocities; non-finite values become 0
};

enum class DriveRequest : std::uint8_t { kEnable, kQuickStop, kFaultReset, kDisable };

class JointBus {
 public:
  virtual ~JointBus() = default;
  // Fills `out` with the latest feedback. Returns false when no joint has fresh feedback.
  virtual bool read(JointBusFeedback& out) noexcept = 0;
  // Queues the target velocities for the next cycle.
  virtual void write(const JointCommand& cmd) noexcept = 0;
  // joint: 0..kJoints-1, or -1 for every joint.
  virtual void request(DriveRequest r, int joint = -1) noexcept = 0;
};

}  // namespace hal
