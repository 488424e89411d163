#pragma once
// What `ivpf-sim e2e` does besides starting processes: the firmware's configuration for a
// scenario, its telemetry read back, the run's metrics from that telemetry (through
// sim::report::RunMetrics, as the in-process runs), and the comparison with the in-process run within the
// tolerances of docs/firmware.md; for a task (targets:) the goals file for ivpf-ctl, what ivpf-ctl
// reported, and the comparison of the legs.
#include <cstdio>
#include <istream>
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
// A task (s.targets) is configured without a target and with the command socket at
// task_socket_path(dir), its duration s.duration + kTaskHoldMarginS (the goals come after the
// start). Returns the file's path, or an empty string when it cannot be written.
std::string write_firmware_config(const Scenario& s, const FirmwareRunOptions& o, const std::string& dir);

// --- A task on the bus: its goals reach the firmware through its command socket (ivpf-ctl) ------

// Scene time the firmware of a task may hold, waiting for its goals, beyond the scenario's
// duration: the run is cut to the scenario's duration from the first goal's start.
inline constexpr double kTaskHoldMarginS = 5.0;

std::string task_socket_path(const std::string& dir);

// Why this task cannot run on the bus, or empty. A moving goal (waypoints) is refused: the
// simulator hands its pose to the cycle before every cycle (the goal queue's `move`), which the
// command socket does not carry; streamed (`stream`) it would be another goal with another
// arrival rule.
std::string task_refusal(const Scenario& s);

// Writes dir/goals.yaml, the task's goals as `ivpf-ctl queue FILE` reads them (position,
// orientation, tolerance, dwell_s, speed_scale). Returns its path, or empty when it cannot be
// written.
std::string write_goals_file(const Scenario& s, const std::string& dir);

// A leg as the firmware reported it: the cycles (the event's `cycle`, which counts the cycles
// begun, so the telemetry row of that cycle is cycle - 1) and control times of its events.
struct LegEvents {
  long long started_cycle = -1;   // -1: never started
  long long arrived_cycle = -1;   // -1: never arrived
  double started_t_s = -1.0;
  double arrived_t_s = -1.0;
  std::string abandoned;          // the reason of an `abandoned` event
};

// What `ivpf-ctl --json queue FILE --wait` printed: the queue's reply, then the subscription's
// goal events and state changes, one JSON object a line.
struct TaskLog {
  bool replied = false;           // the queue's reply was read
  bool accepted = false;
  std::string error;              // refused: the error's name (unreachable, in-obstacle, not-ready, ...)
  std::string message;            // and its message
  std::vector<int> ids;           // the goals' ids, in the task's order
  std::vector<LegEvents> legs;    // per goal of the reply, in the task's order
  std::string stopped;            // a state change to stopping, stopped or start-failed: its fault (or state)
};

// Reads ivpf-ctl's lines from `in` (`name` for the errors: a line that is not JSON, a reply
// without its goals, more ids than the task has goals).
hal::Result<> parse_ctl_output(std::istream& in, const std::string& name, std::size_t goals, TaskLog& log);

// The arrival time tolerance of one leg: the single-target runs' max(0.1 s, 3 %) of the
// in-process leg's time (docs/firmware.md, "End to end").
double leg_time_tolerance(double in_process_time_s);

// One row of the firmware's telemetry CSV: cycle, control time, cycle state, measured joint
// positions and velocities, commanded velocities.
struct TelemetryRow {
  long long cycle = 0;
  double t = 0.0;
  int state = 0;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  kinematics::JointVector v = kinematics::JointVector::Zero();
  kinematics::JointVector qd = kinematics::JointVector::Zero();
};

hal::Result<> read_telemetry(const std::string& path, std::vector<TelemetryRow>& rows);

// The run's metrics from the telemetry's rows from the first running cycle on, measured against
// the scenario's true obstacles. A task (`task` given): the rows from the cycle before the first
// goal's start on, their time counted from it (the in-process run's t = 0, its first running
// cycle; and the sensor's to a cycle: e2e-sensor holds the obstacles until the first motion
// command), cut at the scenario's duration; each leg starts and arrives at its events' cycles.
RunResult metrics_from_telemetry(const Scenario& s, const std::vector<TelemetryRow>& rows,
                                 const TaskLog* task = nullptr);

// Prints the comparison of the e2e run with the in-process run to `out`, a line a metric; true
// when arrival and collision agree and every compared metric is within its tolerance. A task
// adds a line a leg ("compare: leg N ..."): arrived equal; the leg's time (start to arrival)
// within leg_time_tolerance; its arrival from the task's start, and the task's time_s, within
// the sum of the legs' tolerances up to it (a late leg starts the next one late by as much).
bool compare_with_in_process(const Metrics& e2e, const Metrics& in_process, std::FILE* out);

}  // namespace sim::cli
