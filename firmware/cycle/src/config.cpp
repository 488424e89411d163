// The configuration's validation (see firmware/cycle/config.hpp): every field's range, then the
// controller's, the safety layer's and the route's own checks.
#include <algorithm>
#include <cstdio>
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
  if (!(w.sensor_timeout_s >= 0.0)) return "watchdog.sensor_timeout_s: must be > 0 (or 0: from the sensor's declaration)";
  if (!(w.obstacle_stale_s >= 0.0)) return "watchdog.obstacle_stale_s: must be > 0 (or 0: from the sensor's declaration)";
  const SensorConfig& s = c.sensor;
  if (!(s.rate_hz >= 1.0 && s.rate_hz <= 1000.0)) return "sensor.rate_hz: must be in [1, 1000]";
  if (!(s.latency_s >= 0.0 && s.latency_s <= 1.0)) return "sensor.latency_s: must be in [0, 1]";
  if (!(s.latency_jitter_s >= 0.0 && s.latency_jitter_s <= s.latency_s)) {
    return "sensor.latency_jitter_s: must be in [0, sensor.latency_s] (the latency varies around its nominal, never below 0)";
  }
  if (s.lost_lists < 0 || s.lost_lists > 10) return "sensor.lost_lists: must be in [0, 10]";
  if (!(s.noise_m >= 0.0 && s.noise_m <= 0.5)) return "sensor.noise_m: must be in [0, 0.5]";
  if (!(s.velocity_noise_m_s >= 0.0 && s.velocity_noise_m_s <= 5.0)) return "sensor.velocity_noise_m_s: must be in [0, 5]";
  if (!(s.max_speed_m_s > 0.0 && s.max_speed_m_s <= w.max_obstacle_speed)) {
    return "sensor.max_speed_m_s: must be > 0 and <= watchdog.max_obstacle_speed (faster obstacles are refused as implausible)";
  }
  if (!(s.max_accel_m_s2 >= 0.0 && s.max_accel_m_s2 <= 100.0)) return "sensor.max_accel_m_s2: must be in [0, 100]";
  if (!(s.max_margin_m >= 0.0 && s.max_margin_m <= 2.0)) return "sensor.max_margin_m: must be in [0, 2]";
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

SensorTiming sensor_timing(const Config& c) noexcept {
  const SensorConfig& s = c.sensor;
  const double period = 1.0 / s.rate_hz;
  SensorTiming t;
  t.stale_s = c.watchdog.obstacle_stale_s > 0.0
                  ? c.watchdog.obstacle_stale_s
                  : s.latency_s + s.latency_jitter_s + period * (1.0 + static_cast<double>(s.lost_lists));
  t.timeout_s = c.watchdog.sensor_timeout_s > 0.0
                    ? c.watchdog.sensor_timeout_s
                    : std::max(0.25, period * (2.0 + static_cast<double>(s.lost_lists)) + 2.0 * s.latency_jitter_s);
  t.margins = s.noise_m > 0.0 || s.velocity_noise_m_s > 0.0 || s.max_accel_m_s2 > 0.0;
  return t;
}

namespace {

// A watchdog value given against the sensor's declaration: refused where the sensor, as declared,
// could never meet it, naming both.
hal::Result<> consistent_sensor(const Config& c) {
  const SensorConfig& s = c.sensor;
  const WatchdogConfig& w = c.watchdog;
  char msg[320];
  const double newest = s.latency_s + s.latency_jitter_s + 1.0 / s.rate_hz;
  if (w.obstacle_stale_s > 0.0 && w.obstacle_stale_s < newest) {
    std::snprintf(msg, sizeof msg,
                  "%.3f s is below the newest list's age at its oldest, sensor.latency_s + sensor.latency_jitter_s + "
                  "1/sensor.rate_hz = %.3f s: every track would be stale between lists (raise it, or leave it out "
                  "to derive it)",
                  w.obstacle_stale_s, newest);
    return hal::Error{"", "watchdog.obstacle_stale_s", msg};
  }
  const double gap = 1.0 / s.rate_hz + 2.0 * s.latency_jitter_s;
  if (w.sensor_timeout_s > 0.0 && w.sensor_timeout_s <= gap) {
    std::snprintf(msg, sizeof msg,
                  "%.3f s is not above the sensor's longest gap between two lists, 1/sensor.rate_hz + 2 x "
                  "sensor.latency_jitter_s = %.3f s: the arm would stop between lists (raise it, or leave it out "
                  "to derive it)",
                  w.sensor_timeout_s, gap);
    return hal::Error{"", "watchdog.sensor_timeout_s", msg};
  }
  const double first = newest;  // the first list's arrival at its latest: the same sum
  if (w.startup_timeout_s <= first) {
    std::snprintf(msg, sizeof msg,
                  "%.3f s is not above the first list's arrival at its latest, sensor.latency_s + "
                  "sensor.latency_jitter_s + 1/sensor.rate_hz = %.3f s",
                  w.startup_timeout_s, first);
    return hal::Error{"", "watchdog.startup_timeout_s", msg};
  }
  return {};
}

}  // namespace

hal::Result<> validate(const Config& c) {
  if (const char* why = invalid(c)) return field_error(why);
  if (hal::Result<> r = consistent_sensor(c); !r) return r;
  return {};
}

}  // namespace firmware::cycle
