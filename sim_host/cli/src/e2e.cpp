// The files and the bookkeeping of `ivpf-sim e2e` (see e2e.hpp).
#include "e2e.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "firmware/config/cell_yaml.hpp"
#include "firmware/config/parameter_yaml.hpp"
#include "sim/report/run_metrics.hpp"
#include "sim/sensor_model.hpp"

namespace sim::cli {
namespace {

struct Check {
  const char* name;
  double e2e;
  double sim;
  double tol;
};

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

std::string quat(const Quat& q) {
  return "[" + num(q.w()) + ", " + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + "]";
}

// The time of an event's cycle in the telemetry's control time: the row of cycle `event_cycle` - 1
// (an event counts the cycles begun, a row those before it), or, when that row was dropped, the
// nearest row before it and a period a cycle after. -1 when no row comes before it.
double row_time(const std::vector<TelemetryRow>& rows, long long event_cycle, double period_s) {
  const long long want = event_cycle - 1;
  const TelemetryRow* best = nullptr;
  for (const TelemetryRow& r : rows) {
    if (r.cycle > want) break;
    best = &r;
  }
  if (best == nullptr) return -1.0;
  return best->t + static_cast<double>(want - best->cycle) * period_s;
}

}  // namespace

std::string write_firmware_config(const Scenario& s, const FirmwareRunOptions& o, const std::string& dir) {
  std::ostringstream y;
  const bool task = !s.targets.empty();
  y << "# written by ivpf-sim e2e from " << s.file << "\n";
  y << "can: " << o.can << "\ntime_scale: " << num(o.time_scale) << "\nrate_hz: " << num(s.control_rate)
    << "\nduration_s: " << num(task ? s.duration + kTaskHoldMarginS : s.duration)
    << "\nexit_on_arrival: true\nsettle_s: " << num(s.settle_time)
    << "\nhand: " << (s.hand == kinematics::HandModel::kFine ? "fine" : "coarse")
    << "\nfingers: " << (s.fingers == kinematics::Fingers::kTravel ? "travel" : "closed") << "\n";
  y << "cell:\n" << firmware::config::cell_yaml(s.cell, "  ");
  if (task) {
    // No target: the firmware starts, enables the drives and holds for the goals (docs/operate.md).
    // The socket in the work dir, in the process's group (no `ivpf` group in a test VM).
    y << "command_socket:\n  path: " << task_socket_path(dir) << "\n  group: \"\"\n";
  } else {
    y << "target:\n  position: " << vec3(s.target.position) << "\n";
    if (s.target.has_orientation) y << "  orientation: " << quat(s.target.orientation) << "\n";
    y << "  tolerance: " << num(s.tolerance) << "\n";
  }
  y << "ivpf:\n" << firmware::config::ivpf_parameters_yaml(s.params, "  ");
  y << "safety:\n";
  for (const char* const* n = ivpf::safety::safety_parameter_names(); *n != nullptr; ++n) {
    double v = 0.0;
    ivpf::safety::get_safety_parameter(s.safety, *n, v);
    if (std::string(*n) == "enabled") {
      y << "  enabled: " << (v != 0.0 ? "true" : "false") << "\n";
    } else {
      y << "  " << *n << ": " << num(v) << "\n";
    }
  }
  y << "watchdog:\n  overrun_max_gap_periods: " << num(o.overrun_gap_periods)
    << "\n  overrun_fault_cycles: " << o.overrun_fault_cycles
    << "\n  feedback_missing_cycles: " << o.feedback_missing_cycles << "\n  startup_timeout_s: 10\n";
  const SensorDeclaration d = sensor_declaration(s);  // the sensor as e2e-sensor runs it
  y << "sensor:\n  rate_hz: " << num(d.rate_hz) << "\n  latency_s: " << num(d.latency_s)
    << "\n  latency_jitter_s: " << num(d.latency_jitter_s) << "\n  noise_m: " << num(d.noise_m)
    << "\n  velocity_noise_m_s: " << num(d.velocity_noise_m_s) << "\n  max_accel_m_s2: " << num(d.max_accel_m_s2)
    << "\n  lost_lists: " << d.lost_lists << "\n";
  y << "telemetry:\n  csv: " << dir << "/telemetry.csv\n";
  const std::string path = dir + "/firmware.yaml";
  std::ofstream f(path);
  f << y.str();
  return f ? path : std::string();
}

std::string task_socket_path(const std::string& dir) { return dir + "/ivpf-fw.sock"; }

std::string task_refusal(const Scenario& s) {
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    if (!s.targets[i].waypoints.empty()) {
      return "targets[" + std::to_string(i) +
             "]: a moving goal (waypoints) does not run on the bus: its pose would have to be streamed to the "
             "firmware every cycle, which the command socket does not carry; use ivpf-sim run";
    }
  }
  return {};
}

std::string write_goals_file(const Scenario& s, const std::string& dir) {
  std::ostringstream y;
  y << "# written by ivpf-sim e2e from " << s.file << ": its targets, for ivpf-ctl queue\ngoals:\n";
  for (const ScenarioGoal& g : s.targets) {
    y << "  - position: " << vec3(g.target.position) << "\n";
    if (g.target.has_orientation) y << "    orientation: " << quat(g.target.orientation) << "\n";
    y << "    tolerance: " << num(g.tolerance) << "\n    dwell_s: " << num(g.dwell_s)
      << "\n    speed_scale: " << num(g.speed_scale) << "\n";
  }
  const std::string path = dir + "/goals.yaml";
  std::ofstream f(path);
  f << y.str();
  return f ? path : std::string();
}

hal::Result<> parse_ctl_output(std::istream& in, const std::string& name, std::size_t goals, TaskLog& log) {
  using nlohmann::json;
  log = TaskLog{};
  std::vector<json> events;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object()) {
      hal::Error e{name, "", "not a JSON object: " + line.substr(0, 80)};
      e.line = n;
      return e;
    }
    if (j.contains("ok")) {  // the queue's reply (ivpf-ctl prints no other)
      log.replied = true;
      log.accepted = j.value("ok", false);
      if (!log.accepted) {
        log.error = j.value("error", std::string("?"));
        log.message = j.value("message", std::string());
        continue;
      }
      const json* ids = j.contains("goals") ? &j["goals"] : nullptr;
      if (ids == nullptr || !ids->is_array()) {
        hal::Error e{name, "goals", "the queue's reply carries no goal ids"};
        e.line = n;
        return e;
      }
      for (const json& id : *ids) log.ids.push_back(id.is_number_integer() ? id.get<int>() : -1);
      if (log.ids.size() != goals) {
        hal::Error e{name, "goals",
                     std::to_string(log.ids.size()) + " ids for a task of " + std::to_string(goals) + " goals"};
        e.line = n;
        return e;
      }
      continue;
    }
    if (!j.contains("event")) continue;  // telemetry: not subscribed to
    const std::string ev = j.value("event", std::string());
    if (ev == "state") {
      const std::string st = j.value("state", std::string());
      if (log.stopped.empty() && (st == "stopping" || st == "stopped" || st == "start-failed")) {
        log.stopped = j["fault"].is_string() ? j["fault"].get<std::string>() : st;
      }
      continue;
    }
    events.push_back(j);
  }
  log.legs.assign(log.ids.size(), LegEvents{});
  for (const json& j : events) {
    const int id = j.value("goal", -1);
    std::size_t k = 0;
    while (k < log.ids.size() && log.ids[k] != id) ++k;
    if (k == log.ids.size()) continue;  // another client's goal
    LegEvents& l = log.legs[k];
    const std::string ev = j.value("event", std::string());
    const long long cycle = j.value("cycle", -1LL);
    const double t = j.value("t_s", -1.0);
    if (ev == "started" && l.started_cycle < 0) {
      l.started_cycle = cycle;
      l.started_t_s = t;
    } else if (ev == "arrived" && l.arrived_cycle < 0) {
      l.arrived_cycle = cycle;
      l.arrived_t_s = t;
    } else if (ev == "abandoned" && l.abandoned.empty()) {
      l.abandoned = j.value("reason", std::string("?"));
    }
  }
  return {};
}

double leg_time_tolerance(double in_process_time_s) { return std::max(0.1, 0.03 * in_process_time_s); }

hal::Result<> read_telemetry(const std::string& path, std::vector<TelemetryRow>& rows) {
  std::ifstream f(path);
  if (!f) {
    return hal::Error{path, "", "cannot read"};
  }
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<double> c;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) c.push_back(std::strtod(item.c_str(), nullptr));
    if (c.size() < 29) continue;
    TelemetryRow r;
    r.cycle = static_cast<long long>(c[0]);
    r.t = c[2];
    r.state = static_cast<int>(c[3]);
    for (int j = 0; j < 6; ++j) {
      r.q[j] = c[static_cast<std::size_t>(5 + j)];
      r.v[j] = c[static_cast<std::size_t>(11 + j)];
      r.qd[j] = c[static_cast<std::size_t>(23 + j)];
    }
    rows.push_back(r);
  }
  return {};
}

RunResult metrics_from_telemetry(const Scenario& s, const std::vector<TelemetryRow>& rows, const TaskLog* task) {
  report::RunMetrics metrics(s, Planner::kIvpf, Layers::kField, true);
  if (task == nullptr || s.targets.empty()) {
    bool started = false;
    for (const TelemetryRow& r : rows) {
      if (!started && r.state != 1) continue;  // before the first running cycle
      started = true;
      metrics.add(r.t, r.q, r.v, r.qd, Sample{});
    }
    return metrics.take();
  }
  // A task: the legs' events at their rows' control times, counted from the first goal's start.
  const double period = 1.0 / s.control_rate;
  const std::size_t n = std::min(task->legs.size(), s.targets.size());
  std::vector<double> start(n, -1.0);
  std::vector<double> arrival(n, -1.0);
  for (std::size_t k = 0; k < n; ++k) {
    const LegEvents& l = task->legs[k];
    if (l.started_cycle >= 0) start[k] = row_time(rows, l.started_cycle, period);
    if (l.arrived_cycle >= 0) arrival[k] = row_time(rows, l.arrived_cycle, period);
  }
  if (n == 0 || start[0] < 0.0) return metrics.take();  // the task never started: no leg, no sample
  // t = 0 one cycle before the first goal's start, as in process: there the goals are queued
  // before the first running cycle, which enters running and runs none, and the first starts in
  // the cycle after it. Whenever ivpf-ctl's queue arrived, the runs then share their time axis.
  const double t0 = start[0] - period;
  std::vector<bool> started(n, false);
  std::vector<bool> arrived(n, false);
  for (const TelemetryRow& r : rows) {
    if (r.cycle < task->legs[0].started_cycle - 2) continue;  // before the row before the start's row: holding
    const double t = r.t - t0;
    if (t > s.duration + 0.5 * period) break;  // the in-process run's length
    // The events of this row's cycle, in the cycle's order: a leg starts, arrives; the next starts.
    for (std::size_t k = 0; k < n; ++k) {
      // (At the events' own times: a row dropped from the telemetry moves the sample, not the event.)
      if (!started[k] && start[k] >= 0.0 && r.t >= start[k] - 0.5 * period) {
        metrics.start_leg(static_cast<int>(k), start[k] - t0);
        started[k] = true;
      }
      if (started[k] && !arrived[k] && arrival[k] >= 0.0 && r.t >= arrival[k] - 0.5 * period) {
        metrics.arrive_leg(static_cast<int>(k), arrival[k] - t0);
        arrived[k] = true;
      }
    }
    metrics.add(t, r.q, r.v, r.qd, Sample{});
  }
  return metrics.take();
}

namespace {

// A task's legs, a line each: arrived equal; when both arrived, the leg's time (start to arrival)
// within leg_time_tolerance of the in-process leg's, and its arrival from the task's start
// (start_s + time_s) within the sum of the tolerances of the legs up to it: a leg that arrives
// late starts the next late by as much (the dwell counts the same cycles in both runs). The
// leg's nearest approach to an obstacle within the runs' 5 mm on distances.
bool compare_legs(const Metrics& a, const Metrics& b, std::FILE* out) {
  if (a.legs.size() != b.legs.size()) {
    std::fprintf(out, "compare: legs e2e %zu in-process %zu  MISMATCH\n", a.legs.size(), b.legs.size());
    return false;
  }
  bool ok = true;
  double sum_tol = 0.0;
  for (std::size_t k = 0; k < b.legs.size(); ++k) {
    const LegMetrics& x = a.legs[k];
    const LegMetrics& y = b.legs[k];
    const double tol = leg_time_tolerance(y.arrived ? y.time_s : 0.0);
    sum_tol += tol;
    std::fprintf(out, "compare: leg %zu arrived %s/%s %s", k + 1, x.arrived ? "yes" : "no", y.arrived ? "yes" : "no",
                 x.arrived == y.arrived ? "ok" : "MISMATCH");
    ok = ok && x.arrived == y.arrived;
    if (x.arrived && y.arrived) {
      const double at_x = x.start_s + x.time_s;
      const double at_y = y.start_s + y.time_s;
      const double d_leg = std::abs(x.time_s - y.time_s);
      const double d_at = std::abs(at_x - at_y);
      const bool leg_ok = d_leg <= tol;
      const bool at_ok = d_at <= sum_tol;
      ok = ok && leg_ok && at_ok;
      std::fprintf(out, "; time_s e2e %.4f in-process %.4f |diff| %.4f tolerance %.3g %s", x.time_s, y.time_s, d_leg, tol,
                   leg_ok ? "ok" : "OUT");
      std::fprintf(out, "; arrival e2e %.4f in-process %.4f |diff| %.4f tolerance %.3g %s", at_x, at_y, d_at, sum_tol,
                   at_ok ? "ok" : "OUT");
    }
    const bool finite = std::isfinite(x.min_distance_m) && std::isfinite(y.min_distance_m);
    const bool d_ok = finite ? std::abs(x.min_distance_m - y.min_distance_m) <= 0.005
                             : std::isfinite(x.min_distance_m) == std::isfinite(y.min_distance_m);
    ok = ok && d_ok;
    std::fprintf(out, "; min_distance_m e2e %.5g in-process %.5g |diff| %.3g tolerance 0.005 %s\n", x.min_distance_m,
                 y.min_distance_m, finite ? std::abs(x.min_distance_m - y.min_distance_m) : 0.0, d_ok ? "ok" : "OUT");
  }
  return ok;
}

}  // namespace

bool compare_with_in_process(const Metrics& e2e, const Metrics& in_process, std::FILE* out) {
  const Metrics& a = e2e;
  const Metrics& b = in_process;
  // Tolerances (docs/firmware.md): 5 mm on distances, 0.1 s / 3 % on times and path lengths.
  // The firmware's separation monitor may scale commands down where the in-process run has
  // none; its effect stays inside these. A task's time_s is its last leg's arrival: the legs'
  // tolerances add up to it (compare_legs).
  double time_tol = std::max(0.1, 0.03 * b.time_s);
  if (!b.legs.empty()) {
    time_tol = 0.0;
    for (const LegMetrics& l : b.legs) time_tol += leg_time_tolerance(l.arrived ? l.time_s : 0.0);
  }
  const Check checks[] = {
      {"time_s", a.time_s, b.time_s, time_tol},
      {"min_d1_m", a.min_d1_m, b.min_d1_m, 0.005},
      {"min_d2_m", a.min_d2_m, b.min_d2_m, 0.005},
      {"min_distance_m", a.min_distance_m, b.min_distance_m, 0.005},
      {"final_d0_m", a.final_d0_m, b.final_d0_m, 0.005},
      {"path_length_m", a.path_length_m, b.path_length_m, std::max(0.01, 0.03 * b.path_length_m)},
      {"peak_joint_speed", a.peak_joint_speed, b.peak_joint_speed, 0.02},
  };
  bool ok = a.arrived == b.arrived && a.collision == b.collision;
  std::fprintf(out, "compare: arrived %s/%s, collision %s/%s%s\n", a.arrived ? "yes" : "no", b.arrived ? "yes" : "no",
               a.collision ? "yes" : "no", b.collision ? "yes" : "no", ok ? "" : "  MISMATCH");
  for (const Check& c : checks) {
    const bool finite = std::isfinite(c.e2e) && std::isfinite(c.sim);
    const bool pass = finite ? std::abs(c.e2e - c.sim) <= c.tol : (std::isfinite(c.e2e) == std::isfinite(c.sim));
    ok = ok && pass;
    std::fprintf(out, "compare: %-17s e2e %-10.5g in-process %-10.5g |diff| %-9.3g tolerance %-7.3g %s\n", c.name,
                 c.e2e, c.sim, finite ? std::abs(c.e2e - c.sim) : 0.0, c.tol, pass ? "ok" : "OUT");
  }
  std::fprintf(out, "compare: jerk_cost e2e %.4g in-process %.4g (not compared: the drives report velocity in 0.1 mrad/s)\n",
               a.jerk_cost, b.jerk_cost);
  if (!b.legs.empty() && !compare_legs(a, b, out)) ok = false;
  std::fprintf(out, "compare: %s\n",
               ok ? "e2e matches the in-process simulation within the tolerances" : "OUTSIDE the tolerances");
  return ok;
}

}  // namespace sim::cli
