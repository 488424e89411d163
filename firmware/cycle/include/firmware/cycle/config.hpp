#pragma once
// The firmware's configuration types: everything ivpf-fw reads from its config file and flags
// (the reader is firmware::app's, config_file.hpp), validated once at start-up
// (docs/firmware.md, "Configuration"). Start-up code: validate() and apply_joint_limits() may
// allocate (their error messages) and do not throw; the cycle only reads a Config.
#include <array>
#include <cstdint>
#include <string>

#include "ivpf/fields.hpp"
#include "ivpf/parameters.hpp"
#include "ivpf/route/route.hpp"
#include "ivpf/safety/safety_filter.hpp"
#include "hal/joint_bus.hpp"
#include "hal/joint_limits.hpp"
#include "ivpf/world/self.hpp"
#include "hal/base/result.hpp"
#include "kinematics/model.hpp"

namespace firmware::cycle {

// Watchdogs and the fault reaction (docs/firmware.md, "Watchdogs").
struct WatchdogConfig {
  int feedback_missing_cycles = 3;     // a drive's TPDO missing this many cycles in a row -> stop
  double sensor_timeout_s = 0.25;      // no obstacle list for this long -> stop
  double obstacle_stale_s = 0.10;      // a track not updated for this long: last pose, counted stale
  double overrun_tolerance = 0.5;      // a cycle starting later than (1 + this) periods overruns
  int overrun_fault_cycles = 3;        // this many overruns in a row -> stop
  double overrun_max_gap_periods = 4.0;  // one gap this long (in periods) -> stop at once
  int quick_stop_delay_cycles = 2;     // zero velocity for this many cycles, then quick stop
  double startup_timeout_s = 5.0;      // drives enabled and sensor heard within this, else refuse
  bool require_sensor = true;          // start (and keep running) only with obstacle data
  double joint_limit_tolerance = 0.02; // rad beyond a joint's limit that feedback may read
  double velocity_tolerance = 1.5;     // |feedback velocity| <= this * joint speed limit + 0.05
  double workspace_radius = 3.0;       // m: obstacle centres farther from the base are invalid
  double max_obstacle_speed = 5.0;     // m/s
  double max_obstacle_size = 2.0;      // m: any size entry above this is invalid
};

// The speed-and-separation monitor (docs/firmware.md, "Safety envelope").
struct EnvelopeConfig {
  bool enabled = true;
  double reaction_time_s = 0.04;  // T_r: sensing + cycle + drive latency
  double stop_decel = 1.0;        // a_s [m/s^2]: deceleration of the arm's closest point in a stop
  double v_h_min = 0.0;           // [m/s] floor of the obstacle's approach speed (ISO: 1.6 for humans)
  double intrusion = 0.0;         // C [m]
  double z_d = 0.003;             // Z_d [m]: obstacle position uncertainty
  double z_r = 0.001;             // Z_r [m]: robot position uncertainty
};

struct TelemetryConfig {
  std::string csv_path;           // empty: no CSV
  int every = 1;                  // write every n-th cycle record
};

// The command socket (firmware/command/, docs/operate.md): `command_socket:` / --socket.
struct CommandSocketConfig {
  std::string path = "/run/ivpf/ivpf-fw.sock";  // empty: no socket
  std::string group = "ivpf";                   // the socket's group (mode 0660)
};

struct Config {
  std::string can = "vcan0";
  double rate_hz = 250.0;
  // Simulation under emulation only (the e2e runs in a VM): ivpf-fw's clock is a hal::ScaledClock
  // with this scale, so scene time runs this many times slower than the wall clock; nothing else
  // reads it. The arm itself always runs at 1.
  double time_scale = 1.0;
  bool rt = false;
  bool exit_on_arrival = false;   // leave the loop settle_s after d0 < tolerance
  bool has_target = false;
  int rt_priority = 80;
  double collect_fraction = 0.6;  // in-cycle deadline for feedback, fraction of the period
  double duration_s = 0.0;        // 0: run until stopped
  double tolerance = 0.01;        // m
  double settle_s = 0.0;
  // Which faults the bus backend resets when it finds a drive in Fault at start-up (docs/firmware.md,
  // "Start-up"): those this controller's absence causes, all, or none; the rest refuse the start.
  hal::StartupFaultReset startup_fault_reset = hal::StartupFaultReset::kCommunication;
  ivpf::Target target;
  kinematics::HandModel hand = kinematics::HandModel::kFine;
  kinematics::Fingers fingers = kinematics::Fingers::kTravel;  // `fingers:` travel | closed
  ivpf::world::Cell cell;  // `cell:` the mounting plane (on, at z = 0, by default)
  ivpf::Parameters params = ivpf::tuned();
  WatchdogConfig watchdog;
  ivpf::safety::SafetyParameters safety;  // the safety layer under the field (docs/safety.md)
  ivpf::route::RouteParameters route;    // the way round a stall (docs/route.md)
  EnvelopeConfig envelope;
  TelemetryConfig telemetry;
  CommandSocketConfig command_socket;
};

// Applies the bus file's per-drive limits (ivpf-fw --bus; keys max_speed, position_lower,
// position_upper of nodes.joint_N, can::config::BusFile::limits) to `robot.limits` before the controller
// model is made, so every layer (field, safety, limits, watchdogs) sees them. They may only
// tighten a limit: a speed above the table's, or a position range outside it, is refused (field
// "nodes.joint_N.KEY") and nothing is changed; a continuous joint may be given a position range.
hal::Result<> apply_joint_limits(const std::array<hal::DriveLimits, kinematics::kDof>& drive_limits,
                                 kinematics::Model& robot);

// Whether the configuration is usable; the error names the field.
hal::Result<> validate(const Config& c);

}  // namespace firmware::cycle
