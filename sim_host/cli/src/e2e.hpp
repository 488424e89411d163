#pragma once
// What `ivpf-sim e2e` does besides starting processes: the firmware's configuration for a
// scenario, its telemetry read back, the run's metrics from that telemetry (through
// sim::report::RunMetrics, as the in-process runs), and the comparison with the in-process run within the
// tolerances of docs/firmware.md.
#include <cstdio>
#include <string>
#include <vector>

#include "hal/base/result.hpp"
#include "sim/sitl/simulation.hpp"

namespace sim::cli {

// The firmware's side of an e2e run (the ivpf-fw configuration beyond the scenario's).
struct FirmwareRunOptions {
  std::string can = "vcan0";
  double time_scale = 1.0;           // > 1 in a slow VM: docs/firmware.md, "Timing"
  double overrun_gap_periods = 4.0;  // the firmware defaults
  int overrun_fault_cycles = 3;
  int feedback_missing_cycles = 3;
};

// Writes dir/firmware.yaml: the firmware configured with the scenario's rate, duration, target,
// controller and safety parameters, exiting on arrival, with its telemetry in dir/telemetry.csv.
// Returns the file's path, or an empty string when it cannot be written.
std::string write_firmware_config(const Scenario& s, const FirmwareRunOptions& o, const std::string& dir);

// One row of the firmware's telemetry CSV: control time, cycle state, measured joint positions
// and velocities, commanded velocities.
struct TelemetryRow {
  double t = 0.0;
  int state = 0;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  kinematics::JointVector v = kinematics::JointVector::Zero();
  kinematics::JointVector qd = kinematics::JointVector::Zero();
};

hal::Result<> read_telemetry(const std::string& path, std::vector<TelemetryRow>& rows);

// The run's metrics from the telemetry's rows from the first running cycle on, measured against
// the scenario's true obstacles.
RunResult metrics_from_telemetry(const Scenario& s, const std::vector<TelemetryRow>& rows);

// Prints the comparison of the e2e run with the in-process run to `out`, a line a metric; true
// when arrival and collision agree and every compared metric is within its tolerance.
bool compare_with_in_process(const Metrics& e2e, const Metrics& in_process, std::FILE* out);

}  // namespace sim::cli
