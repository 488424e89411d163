// The files and the bookkeeping of `ivpf-sim e2e` (see e2e.hpp).
#include "e2e.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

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

}  // namespace

std::string write_firmware_config(const Scenario& s, const FirmwareRunOptions& o, const std::string& dir) {
  std::ostringstream y;
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  y << "# written by ivpf-sim e2e from " << s.file << "\n";
  y << "can: " << o.can << "\ntime_scale: " << num(o.time_scale) << "\nrate_hz: " << num(s.control_rate) << "\nduration_s: " << num(s.duration)
    << "\nexit_on_arrival: true\nsettle_s: " << num(s.settle_time)
    << "\nhand: " << (s.hand == kinematics::HandModel::kFine ? "fine" : "coarse")
    << "\nfingers: " << (s.fingers == kinematics::Fingers::kTravel ? "travel" : "closed") << "\n";
  y << "cell:\n" << firmware::config::cell_yaml(s.cell, "  ");
  y << "target:\n  position: [" << num(s.target.position.x()) << ", " << num(s.target.position.y()) << ", "
    << num(s.target.position.z()) << "]\n";
  if (s.target.has_orientation) {
    const auto& q = s.target.orientation;
    y << "  orientation: [" << num(q.w()) << ", " << num(q.x()) << ", " << num(q.y()) << ", " << num(q.z()) << "]\n";
  }
  y << "  tolerance: " << num(s.tolerance) << "\n";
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
    << "\n  velocity_noise_m_s: " << num(d.velocity_noise_m_s) << "\n  max_accel_m_s2: " << num(d.max_accel_m_s2) << "\n";
  y << "telemetry:\n  csv: " << dir << "/telemetry.csv\n";
  const std::string path = dir + "/firmware.yaml";
  std::ofstream f(path);
  f << y.str();
  return f ? path : std::string();
}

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

RunResult metrics_from_telemetry(const Scenario& s, const std::vector<TelemetryRow>& rows) {
  report::RunMetrics metrics(s, Planner::kIvpf, Layers::kField, true);
  bool started = false;
  for (const TelemetryRow& r : rows) {
    if (!started && r.state != 1) continue;  // before the first running cycle
    started = true;
    metrics.add(r.t, r.q, r.v, r.qd, Sample{});
  }
  return metrics.take();
}

bool compare_with_in_process(const Metrics& e2e, const Metrics& in_process, std::FILE* out) {
  const Metrics& a = e2e;
  const Metrics& b = in_process;
  // Tolerances (docs/firmware.md): 5 mm on distances, 0.1 s / 3 % on times and path lengths.
  // The firmware's separation monitor may scale commands down where the in-process run has
  // none; its effect stays inside these.
  const Check checks[] = {
      {"time_s", a.time_s, b.time_s, std::max(0.1, 0.03 * b.time_s)},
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
  std::fprintf(out, "compare: %s\n",
               ok ? "e2e matches the in-process simulation within the tolerances" : "OUTSIDE the tolerances");
  return ok;
}

}  // namespace sim::cli
