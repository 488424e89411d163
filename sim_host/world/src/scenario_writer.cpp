// Scenario -> YAML (see sim/scenario_writer.hpp). The reader is sim_host/src/scenario.cpp.
#include "sim/scenario_writer.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "firmware/config/cell_yaml.hpp"
#include "hal/base/enum_names.hpp"
#include "ivpf/parameters.hpp"
#include "sim/text_file.hpp"

namespace sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

template <typename Derived>
std::string list(const Eigen::MatrixBase<Derived>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    s += (i != 0 ? ", " : "") + num(v(i));
  }
  return s + "]";
}

std::string quat(const Quat& q) {
  return "[" + num(q.w()) + ", " + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + "]";
}

// A double-quoted YAML scalar.
std::string quoted(const std::string& v) {
  std::string s = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      s += buf;
    } else {
      s += c;
    }
  }
  return s + "\"";
}

// The VPF baseline's orientation is none whatever the file says (the reader sets it after the
// overrides), so its lines leave it out.
bool read_for(const char* choice, bool vpf) { return !vpf || std::strcmp(choice, "orientation") != 0; }

bool same(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

// The value in degrees whose conversion back to radians (value * pi / 180, as the reader does)
// gives `rad` exactly, when a nearby double does.
double degrees_reading_back_as(double rad) {
  const double d = rad / kDeg;
  double up = d;
  double down = d;
  for (int k = 0; k < 8; ++k) {
    if (up * kDeg == rad) return up;
    if (down * kDeg == rad) return down;
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
  }
  return d;
}

// f(name, value in `want`) for each numeric parameter whose value in `want` differs from the one
// in `have` (read name by name, so f may change `have`).
template <typename F>
void for_each_changed_number(const ivpf::Parameters& want, const ivpf::Parameters& have, F f) {
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    double w = 0.0;
    double h = 0.0;
    ivpf::get_parameter(want, *n, w);
    ivpf::get_parameter(have, *n, h);
    if (!same(w, h)) f(*n, w);
  }
}

// The same for the choice parameters (their names in `want`).
template <typename F>
void for_each_changed_choice(const ivpf::Parameters& want, const ivpf::Parameters& have, F f) {
  for (const char* const* n = ivpf::choice_parameter_names(); *n != nullptr; ++n) {
    const char* w = ivpf::get_choice_parameter(want, *n);
    if (std::strcmp(w, ivpf::get_choice_parameter(have, *n)) != 0) f(*n, w);
  }
}

// The numeric parameters of `want` that differ from `have`, as override lines, applied to `have`
// as the reader would (vpf: tangential and orientation are not read for the VPF baseline).
std::string overrides(const ivpf::Parameters& want, ivpf::Parameters& have, bool vpf) {
  std::string out;
  for_each_changed_number(want, have, [&](const char* n, double w) {
    if (std::strcmp(n, "max_joint_speed") == 0) {
      const double deg = degrees_reading_back_as(w);
      out += "    max_joint_speed_deg: " + num(deg) + "\n";
      have.max_joint_speed = deg * kDeg;
    } else {
      out += std::string("    ") + n + ": " + num(w) + "\n";
      ivpf::set_parameter(have, n, w);
    }
  });
  if (!vpf && want.tangential != have.tangential) {
    out += std::string("    tangential: ") + (want.tangential ? "true" : "false") + "\n";
    have.tangential = want.tangential;
  }
  for_each_changed_choice(want, have, [&](const char* n, const char* w) {
    if (!read_for(n, vpf)) return;
    out += std::string("    ") + n + ": " + w + "\n";
    ivpf::set_choice_parameter(have, n, w);
  });
  return out;
}

// Applies the override lines written for the IVPF set to the VPF set the way the reader does
// (planner.overrides go to both): the numeric ones, the speed cap and the choices but the orientation.
void apply_shared(const ivpf::Parameters& ivpf_wanted, const ivpf::Parameters& ivpf_base,
                  ivpf::Parameters& vpf) {
  for_each_changed_number(ivpf_wanted, ivpf_base, [&vpf](const char* n, double w) {
    if (std::strcmp(n, "max_joint_speed") == 0) {
      vpf.max_joint_speed = degrees_reading_back_as(w) * kDeg;
    } else {
      ivpf::set_parameter(vpf, n, w);
    }
  });
  for_each_changed_choice(ivpf_wanted, ivpf_base, [&vpf](const char* n, const char* w) {
    if (!read_for(n, true)) return;
    ivpf::set_choice_parameter(vpf, n, w);
  });
}

const char* type_name(hal::ObstacleShape t) { return hal::to_string(t); }

}  // namespace

Quat canonical_orientation(const Quat& q) {
  Quat c = q.normalized();
  for (int k = 0; k < 16; ++k) {
    const Quat next = Quat(c.w(), c.x(), c.y(), c.z()).normalized();
    if (next.coeffs() == c.coeffs()) {
      break;
    }
    c = next;
  }
  return c;
}

std::string scenario_yaml(const Scenario& s) {
  std::string y = "# Written by ivpf-sim (sim::write_scenario); numbers are exact (%.17g).\n";
  y += "name: " + quoted(s.name) + "\n";
  if (!s.description.empty()) {
    y += "description: " + quoted(s.description) + "\n";
  }
  y += "robot:\n  start_rad: " + list(s.start_q) + "\n";
  y += std::string("  hand: ") + (s.hand == kinematics::HandModel::kFine ? "fine" : "coarse") + "\n";
  y += std::string("  fingers: ") + (s.fingers == kinematics::Fingers::kTravel ? "travel" : "closed") + "\n";
  if (!s.cell.mounting_plane || s.cell.plane_z != 0.0 || s.cell.num_shapes > 0 || s.cell.num_zones > 0) {
    y += "cell:\n" + firmware::config::cell_yaml(s.cell, "  ");
  }
  if (s.targets.empty()) {
    y += "target:\n  position: " + list(s.target.position) + "\n";
    if (s.target.has_orientation) {
      y += "  orientation: " + quat(s.target.orientation) + "\n";
    }
    y += "  tolerance: " + num(s.tolerance) + "\n";
  } else {
    y += "targets:\n";
    for (const ScenarioGoal& g : s.targets) {
      if (g.waypoints.empty()) {
        y += "  - position: " + list(g.target.position) + "\n";
      } else {
        y += "  - waypoints:\n";
        for (const Waypoint& w : g.waypoints) {
          y += "      - {t: " + num(w.t) + ", position: " + list(w.position) + "}\n";
        }
      }
      if (g.target.has_orientation) y += "    orientation: " + quat(g.target.orientation) + "\n";
      y += "    tolerance: " + num(g.tolerance) + "\n";
      y += "    dwell_s: " + num(g.dwell_s) + "\n";
      y += "    speed_scale: " + num(g.speed_scale) + "\n";
    }
  }
  if (!s.obstacles.empty()) {
    y += "obstacles:\n";
  }
  for (const ScenarioObstacle& o : s.obstacles) {
    y += "  - name: " + quoted(o.name) + "\n";
    y += "    id: " + std::to_string(o.id) + "\n";
    y += std::string("    type: ") + type_name(o.type) + "\n";
    y += "    position: " + list(o.position) + "\n";
    y += "    orientation: " + quat(o.orientation) + "\n";
    if (o.type != hal::ObstacleShape::kBox) {
      y += "    radius: " + num(o.radius) + "\n";
    }
    if (o.type == hal::ObstacleShape::kCapsule) {
      y += "    half_length: " + num(o.half_length) + "\n";
    }
    if (o.type == hal::ObstacleShape::kBox) {
      y += "    size: " + list(o.size) + "\n";
    }
    if (o.waypoints.empty()) {
      y += "    velocity: " + list(o.velocity) + "\n";
    } else {
      y += "    waypoints:\n";
      for (const Waypoint& w : o.waypoints) {
        y += "      - {t: " + num(w.t) + ", position: " + list(w.position) + "}\n";
      }
    }
  }
  if (!s.obstacle_a.empty() || !s.obstacle_b.empty()) {
    y += "metrics:\n";
    if (!s.obstacle_a.empty()) y += "  obstacle_a: " + quoted(s.obstacle_a) + "\n";
    if (!s.obstacle_b.empty()) y += "  obstacle_b: " + quoted(s.obstacle_b) + "\n";
  }
  y += "simulation:\n";
  y += "  duration: " + num(s.duration) + "\n";
  y += "  control_rate: " + num(s.control_rate) + "\n";
  y += "  plant_rate: " + num(s.plant_rate) + "\n";
  y += "  max_accel: " + num(s.max_accel) + "\n";
  y += "  settle_time: " + num(s.settle_time) + "\n";
  // The sensor, key by key where it is not the ideal default.
  const Scenario ideal;
  const auto sensor_key = [&y](const char* key, double v, double def) {
    if (v != def) y += std::string("  ") + key + ": " + num(v) + "\n";
  };
  sensor_key("sensor_rate", s.sensor_rate, ideal.sensor_rate);
  sensor_key("sensor_latency", s.sensor_latency, ideal.sensor_latency);
  sensor_key("sensor_latency_jitter", s.sensor_latency_jitter, ideal.sensor_latency_jitter);
  sensor_key("sensor_noise", s.sensor_noise, ideal.sensor_noise);
  sensor_key("sensor_velocity_noise", s.sensor_velocity_noise, ideal.sensor_velocity_noise);
  sensor_key("sensor_dropout", s.sensor_dropout, ideal.sensor_dropout);
  sensor_key("sensor_miss", s.sensor_miss, ideal.sensor_miss);
  sensor_key("sensor_miss_burst", s.sensor_miss_burst, ideal.sensor_miss_burst);
  sensor_key("sensor_max_accel", s.sensor_max_accel, ideal.sensor_max_accel);
  if (s.sensor_seed != ideal.sensor_seed) y += "  sensor_seed: " + std::to_string(s.sensor_seed) + "\n";

  // The reader starts from the named set (and the VPF baseline with, for table1, its zeta and
  // k), applies planner.overrides to both and planner.vpf_overrides to the VPF set.
  const bool table1 = s.parameter_set == "table1";
  const bool paper = s.parameter_set == "paper";
  const ivpf::Parameters base = table1 ? ivpf::table1() : paper ? ivpf::paper() : ivpf::tuned();
  ivpf::Parameters have = base;
  const std::string ivpf_lines = overrides(s.params, have, false);
  ivpf::Parameters vpf_have = ivpf::vpf_baseline();
  if (table1) {
    vpf_have.zeta = base.zeta;
    vpf_have.k = base.k;
  }
  apply_shared(s.params, base, vpf_have);
  const std::string vpf_lines = overrides(s.vpf_params, vpf_have, true);
  y += "planner:\n";
  y += std::string("  parameters: ") + (table1 ? "table1" : paper ? "paper" : "tuned") + "\n";
  if (!ivpf_lines.empty()) y += "  overrides:\n" + ivpf_lines;
  if (!vpf_lines.empty()) y += "  vpf_overrides:\n" + vpf_lines;
  y += "  rrt_time: " + num(s.rrt_time) + "\n";
  y += "  rrt_seed: " + std::to_string(s.rrt_seed) + "\n";
  y += "  rrt_clearance: " + num(s.rrt_clearance) + "\n";
  return y;
}

hal::Result<> write_scenario(const Scenario& s, const std::string& path) {
  return write_text_file(path, scenario_yaml(s));
}

}  // namespace sim
