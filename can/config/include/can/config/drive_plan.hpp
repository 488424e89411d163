#pragma once
// The plan of one drive from its EDS/DCF (docs/can.md, "The plan from the EDS"): every object the
// master writes or maps is chosen from what the file declares. The mode (CSV 9, CSP 8, IP 7, PV 3,
// best first, from 0x6502 and the objects each needs), the feedback (0x6041, 0x6064, 0x606C and
// 0x603F; 0x2100 only when the bus file asks), the optional objects (written when present and
// writable, checked when read-only, skipped with a note when absent), the factor group (written
// where writable, read where read-only, the bus file's values where absent), the PDOs the drive
// has, a DCF's configured values; then the whole SDO plan checked against the file. Every problem
// is collected, not only the first. Start-up only (it allocates).
#include <string>
#include <vector>

#include "can/config/eds.hpp"
#include "can/master/master.hpp"
#include "hal/base/result.hpp"

namespace can::config {

struct PlanRequest {
  // The modes the master may use, best first (the bus file's `mode`; default all four).
  std::vector<master::OperatingMode> modes{master::OperatingMode::kCyclicSyncVelocity,
                                           master::OperatingMode::kCyclicSyncPosition,
                                           master::OperatingMode::kInterpolatedPosition,
                                           master::OperatingMode::kProfileVelocity};
  master::VelocityFeedback velocity_feedback = master::VelocityFeedback::kVelocityActual;
  std::uint32_t bitrate = 0;  // the bus's, checked against [DeviceInfo] / [DeviceComissioning]; 0: not checked
};

struct DrivePlan {
  master::DriveConfig cfg;             // the configuration with every choice made
  master::ConfigPlan plan;             // make_config_plan(cfg)
  std::vector<std::string> notes;      // what is skipped, checked, read, superseded, and why
  std::vector<hal::Error> problems;    // refusals; empty: the drive is accepted
  [[nodiscard]] bool accepted() const noexcept { return problems.empty(); }
};

// Plans drive `wanted` (node, times, reactions, units policy and factor group from the bus file)
// against `eds`.
DrivePlan plan_drive(const EdsDictionary& eds, const master::DriveConfig& wanted, const PlanRequest& req = {});

// One line per SDO step: "write 0x1400:01 = 0x80000201 (4 bytes)", "read 0x1000:00, low 16 bits 0x0192".
std::string describe(const master::ConfigStep& st);

}  // namespace can::config
