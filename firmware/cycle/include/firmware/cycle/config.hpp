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
  // 0: derived from the sensor's declaration (sensor_timing below); given, they must be
  // consistent with it.
  double sensor_timeout_s = 0.0;       // no obstacle list for this long -> stop
  double obstacle_stale_s = 0.0;       // a track captured longer ago than this: held, counted stale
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

// The obstacle sensor as declared (`sensor:`, docs/firmware.md "Obstacles"): its timing and its
// errors. The tracker's staleness bound, the sensor watchdog's timeout and the tracks' margins are
// derived from it. The defaults are an ideal sensor at 30 Hz: no latency, no noise, no margins.
struct SensorConfig {
  double rate_hz = 30.0;            // lists per second
  double latency_s = 0.0;           // capture to arrival, nominal
  double latency_jitter_s = 0.0;    // the latency varies by up to this either way (<= latency_s)
  int lost_lists = 2;               // lists in a row that may be lost before a track is stale
  double noise_m = 0.0;             // bound of a reported position's error
  double velocity_noise_m_s = 0.0;  // bound of a reported velocity's error
  double max_speed_m_s = 2.0;       // the obstacles' largest speed (<= watchdog.max_obstacle_speed)
  double max_accel_m_s2 = 0.0;      // the obstacles' largest acceleration (0: not declared)
  double max_margin_m = 0.3;        // a track's margin grows to at most this
  bool estimate_velocity = false;   // `velocity: estimated`: the tracker's own estimate, not the reported one
};

// What the tracker and the sensor watchdog use, from SensorConfig and the watchdog's overrides.
struct SensorTiming {
  double stale_s = 0.1;    // a track whose capture is older: held at its last pose, counted stale
  double timeout_s = 0.25; // no list arrived for this long: stop
  bool margins = false;    // the declaration has an error or dynamics: tracks get margins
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
  SensorConfig sensor;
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

// The derived sensor timing (no heap, noexcept): the staleness bound is the newest list's age at
// its oldest (latency + jitter + one period) plus lost_lists periods, 0.1 s for the default 30 Hz;
// the timeout is the longest gap between two arrivals with lost_lists lost (lost_lists + 2 periods
// + 2 x jitter), at least 0.25 s. A watchdog value given (> 0) is taken instead.
SensorTiming sensor_timing(const Config& c) noexcept;

}  // namespace firmware::cycle
