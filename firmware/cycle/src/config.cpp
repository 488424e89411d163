// The configuration's validation (see firmware/cycle/config.hpp): every field's range, then the
// controller's, the safety layer's and the route's own checks.
#include <string>

#include "firmware/cycle/config.hpp"

namespace firmware::cycle {
namespace {

// "field: reason" (a validation message of this file or of ivpf's) as an Error.
hal::Error field_error(const char* message) {
  const std::string m = message;
  const std::size_t colon = m.find(": ");
  hal::Error e;
  if (colon == std::string::npos) {
    e.reason = m;
  } else {
    e.field = m.substr(0, colon);
    e.reason = m.substr(colon + 2);
  }
  return e;
}

// nullptr when the configuration is usable, else "field: what is wrong".
const char* invalid(const Config& c) noexcept {
  if (c.can.empty() || c.can.size() >= 16) return "can: interface name must have 1-15 characters";
  if (!(c.rate_hz >= 10.0 && c.rate_hz <= 1000.0)) return "rate_hz: must be in [10, 1000]";
  if (!(c.time_scale >= 1.0 && c.time_scale <= 100.0)) return "time_scale: must be in [1, 100]";
  if (!(c.collect_fraction > 0.05 && c.collect_fraction < 0.95)) return "collect_fraction: must be in (0.05, 0.95)";
  if (c.rt_priority < 1 || c.rt_priority > 99) return "rt_priority: must be in [1, 99]";
  if (!(c.duration_s >= 0.0)) return "duration_s: must be >= 0";
  if (!(c.tolerance > 0.0)) return "target.tolerance: must be > 0";
  if (!(c.settle_s >= 0.0)) return "settle_s: must be >= 0";
  // Without a target the arm holds until a goal comes through the command socket.
  if (!c.has_target && c.command_socket.path.empty()) {
    return "no target: give --target x,y,z[,qw,qx,qy,qz] or target.position in the config, or a command socket";
  }
  if (!c.target.position.allFinite() || c.target.position.norm() > 1.5) return "target: position must be finite and within 1.5 m of the base";
  const WatchdogConfig& w = c.watchdog;
  if (w.feedback_missing_cycles < 1 || w.feedback_missing_cycles > 100) return "watchdog.feedback_missing_cycles: must be in [1, 100]";
  if (!(w.sensor_timeout_s > 0.0)) return "watchdog.sensor_timeout_s: must be > 0";
  if (!(w.obstacle_stale_s > 0.0)) return "watchdog.obstacle_stale_s: must be > 0";
  if (!(w.overrun_tolerance > 0.0)) return "watchdog.overrun_tolerance: must be > 0";
  if (w.overrun_fault_cycles < 1) return "watchdog.overrun_fault_cycles: must be >= 1";
  if (!(w.overrun_max_gap_periods > 1.0 + w.overrun_tolerance)) return "watchdog.overrun_max_gap_periods: must exceed 1 + overrun_tolerance";
  if (w.quick_stop_delay_cycles < 0 || w.quick_stop_delay_cycles > 100) return "watchdog.quick_stop_delay_cycles: must be in [0, 100]";
  if (!(w.startup_timeout_s > 0.0)) return "watchdog.startup_timeout_s: must be > 0";
  if (!(w.joint_limit_tolerance >= 0.0)) return "watchdog.joint_limit_tolerance: must be >= 0";
  if (!(w.velocity_tolerance >= 1.0)) return "watchdog.velocity_tolerance: must be >= 1";
  if (!(w.workspace_radius > 0.0)) return "watchdog.workspace_radius: must be > 0";
  if (!(w.max_obstacle_speed > 0.0)) return "watchdog.max_obstacle_speed: must be > 0";
  if (!(w.max_obstacle_size > 0.0)) return "watchdog.max_obstacle_size: must be > 0";
  const EnvelopeConfig& e = c.envelope;
  if (!(e.reaction_time_s >= 0.0)) return "envelope.reaction_time_s: must be >= 0";
  if (!(e.stop_decel > 0.0)) return "envelope.stop_decel: must be > 0";
  if (!(e.v_h_min >= 0.0)) return "envelope.v_h_min: must be >= 0";
  if (!(e.intrusion >= 0.0)) return "envelope.intrusion: must be >= 0";
  if (!(e.z_d >= 0.0)) return "envelope.z_d: must be >= 0";
  if (!(e.z_r >= 0.0)) return "envelope.z_r: must be >= 0";
  if (c.telemetry.every < 1) return "telemetry.every: must be >= 1";
  if (const char* p = ivpf::safety::validate(c.safety)) return p;
  if (const char* p = ivpf::route::validate(c.route)) return p;
  if (const char* p = ivpf::validate(c.params)) return p;
  return nullptr;
}

}  // namespace

hal::Result<> validate(const Config& c) {
  if (const char* why = invalid(c)) return field_error(why);
  return {};
}

}  // namespace firmware::cycle
