// ivpf-fw's configuration file and target flag (firmware/config/config_file.hpp). The controller,
// safety and route sections go through the reader scenario files share (parameter_yaml.cpp).
#include "firmware/config/config_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <variant>
#include <utility>
#include <vector>

#include "firmware/config/cell_yaml.hpp"
#include "firmware/config/parameter_yaml.hpp"
#include "hal/config/reader.hpp"

namespace firmware::config {
namespace {

using cycle::Config;
using cycle::EnvelopeConfig;
using cycle::SensorConfig;
using cycle::WatchdogConfig;

// The error at node `n` (its line) of `file`, field `key` (hal::config's "file:line: key: reason").
hal::Error at(const std::string& file, const YAML::Node& n, const std::string& key, const std::string& reason) {
  return hal::config::Reader(file).error(n, key, reason);
}

// A reader's Result as this file's (ok, error).
bool passed(const hal::Result<>& r, hal::Error& error) {
  if (!r.ok()) error = r.error();
  return r.ok();
}

// A typed read of hal::config::Reader into `out`; else its error into `error`.
template <typename T, typename U>
bool take(hal::Result<U> r, T& out, hal::Error& error) {
  if (!r.ok()) {
    error = r.error();
    return false;
  }
  out = static_cast<T>(std::move(r).value());
  return true;
}

bool read_value(const YAML::Node& n, const std::string& file, const std::string& key, double& out,
                hal::Error& error) {
  return take(hal::config::Reader(file).number(n, key), out, error);
}

bool read_value(const YAML::Node& n, const std::string& file, const std::string& key, int& out, hal::Error& error) {
  return take(hal::config::Reader(file).integer_in(n, key, std::numeric_limits<int>::min(),
                                                   std::numeric_limits<int>::max()),
              out, error);
}

bool read_value(const YAML::Node& n, const std::string& file, const std::string& key, bool& out, hal::Error& error) {
  return take(hal::config::Reader(file).boolean(n, key), out, error);
}

bool get_string(const YAML::Node& n, const std::string& file, const std::string& key, std::string& out,
                hal::Error& error) {
  return take(hal::config::Reader(file).text(n, key), out, error);
}

bool get_vector(const YAML::Node& n, const std::string& file, const std::string& key, std::size_t size,
                std::vector<double>& out, hal::Error& error) {
  if (!n.IsSequence() || n.size() != size) {
    error = at(file, n, key, "expected a list of " + std::to_string(size) + " numbers");
    return false;
  }
  out.assign(size, 0.0);
  for (std::size_t i = 0; i < size; ++i) {
    if (!read_value(n[i], file, key + "[" + std::to_string(i) + "]", out[i], error)) return false;
  }
  return true;
}

// The error's reason only: the callers say where.
hal::Result<> set_orientation_target(const std::vector<double>& q, ivpf::Target& t) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-6) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "orientation quaternion must be unit (norm %.9g)", norm);
    return hal::Error{"", "", buf};
  }
  t.orientation = ivpf::Quat(q[0], q[1], q[2], q[3]);
  t.has_orientation = true;
  return {};
}

// One key of a flat section and the field its value goes to.
struct Key {
  const char* name;
  std::variant<double*, int*, bool*> out;
};

// A section of scalars, `section`.KEY each; a key not in `keys` is an error.
hal::Result<> parse_keys(const YAML::Node& node, const std::string& file, const std::string& section,
                         std::initializer_list<Key> keys) {
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    std::string key = section;
    key += '.';
    key += k;
    const auto* found = std::find_if(keys.begin(), keys.end(), [&](const Key& e) { return k == e.name; });
    if (found == keys.end()) return at(file, kv.first, key, "unknown key");
    const YAML::Node& v = kv.second;
    hal::Error error;
    if (!std::visit([&](auto* out) { return read_value(v, file, key, *out, error); }, found->out)) return error;
  }
  return {};
}

hal::Result<> parse_watchdog(const YAML::Node& node, const std::string& file, Config& c) {
  WatchdogConfig& w = c.watchdog;
  return parse_keys(node, file, "watchdog",
                    {{"feedback_missing_cycles", &w.feedback_missing_cycles},
                     {"sensor_timeout_s", &w.sensor_timeout_s},
                     {"obstacle_stale_s", &w.obstacle_stale_s},
                     {"overrun_tolerance", &w.overrun_tolerance},
                     {"overrun_fault_cycles", &w.overrun_fault_cycles},
                     {"overrun_max_gap_periods", &w.overrun_max_gap_periods},
                     {"quick_stop_delay_cycles", &w.quick_stop_delay_cycles},
                     {"startup_timeout_s", &w.startup_timeout_s},
                     {"require_sensor", &w.require_sensor},
                     {"joint_limit_tolerance", &w.joint_limit_tolerance},
                     {"velocity_tolerance", &w.velocity_tolerance},
                     {"workspace_radius", &w.workspace_radius},
                     {"max_obstacle_speed", &w.max_obstacle_speed},
                     {"max_obstacle_size", &w.max_obstacle_size}});
}

// sensor: the obstacle sensor's declaration (firmware/cycle/config.hpp SensorConfig); `velocity`
// is reported (the sensor's) or estimated (the tracker's own).
hal::Result<> parse_sensor(const YAML::Node& node, const std::string& file, Config& c) {
  SensorConfig& s = c.sensor;
  const std::initializer_list<Key> keys = {{"rate_hz", &s.rate_hz},
                                           {"latency_s", &s.latency_s},
                                           {"latency_jitter_s", &s.latency_jitter_s},
                                           {"lost_lists", &s.lost_lists},
                                           {"noise_m", &s.noise_m},
                                           {"velocity_noise_m_s", &s.velocity_noise_m_s},
                                           {"max_speed_m_s", &s.max_speed_m_s},
                                           {"max_accel_m_s2", &s.max_accel_m_s2},
                                           {"max_margin_m", &s.max_margin_m}};
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    hal::Error error;
    if (k == "velocity") {
      std::string v;
      if (!get_string(kv.second, file, "sensor.velocity", v, error)) return error;
      if (v != "reported" && v != "estimated") {
        return at(file, kv.second, "sensor.velocity", "'" + v + "': reported (the sensor's) or estimated (the tracker's)");
      }
      s.estimate_velocity = v == "estimated";
      continue;
    }
    const auto* found = std::find_if(keys.begin(), keys.end(), [&](const Key& e) { return k == e.name; });
    if (found == keys.end()) return at(file, kv.first, "sensor." + k, "unknown key");
    const std::string key = "sensor." + k;
    if (!std::visit([&](auto* out) { return read_value(kv.second, file, key, *out, error); }, found->out)) return error;
  }
  return {};
}

hal::Result<> parse_cell(const YAML::Node& node, const std::string& file, Config& c) {
  return read_cell(node, file, "cell", c.cell);
}

hal::Result<> parse_envelope(const YAML::Node& node, const std::string& file, Config& c) {
  EnvelopeConfig& e = c.envelope;
  return parse_keys(node, file, "envelope",
                    {{"enabled", &e.enabled},
                     {"reaction_time_s", &e.reaction_time_s},
                     {"stop_decel", &e.stop_decel},
                     {"v_h_min", &e.v_h_min},
                     {"intrusion", &e.intrusion},
                     {"z_d", &e.z_d},
                     {"z_r", &e.z_r}});
}

// ivpf: parameter_set first, so the other keys apply on top of it whatever their order in the
// file; those are the controller parameters of the reader scenario files share.
hal::Result<> parse_ivpf(const YAML::Node& node, const std::string& file, Config& c) {
  if (node["parameter_set"]) {
    std::string set;
    hal::Error error;
    if (!get_string(node["parameter_set"], file, "ivpf.parameter_set", set, error)) return error;
    if (!ivpf::parameter_set(set.c_str(), c.params)) {
      return at(file, node["parameter_set"], "ivpf.parameter_set", "expected tuned, table1, paper or vpf");
    }
  }
  return read_parameters(node, file, "ivpf", c.params, "parameter_set");
}

}  // namespace

hal::Result<ivpf::Target> parse_target(const std::string& text) {
  const auto bad = [](const std::string& reason) { return hal::Error{"--target", "", reason}; };
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(x)) {
      return bad("'" + item + "' is not a number (expected x,y,z[,qw,qx,qy,qz])");
    }
    v.push_back(x);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (v.size() != 3 && v.size() != 7) {
    return bad("expected 3 or 7 numbers (x,y,z[,qw,qx,qy,qz]), got " + std::to_string(v.size()));
  }
  ivpf::Target t;
  t.position = ivpf::Vec3(v[0], v[1], v[2]);
  if (v.size() == 7) {
    const hal::Result<> r = set_orientation_target({v[3], v[4], v[5], v[6]}, t);
    if (!r) return bad(r.error().reason);
  }
  return t;
}

namespace {

// yaml-cpp's own errors (syntax, conversions) at their line.
hal::Error yaml_error(const std::string& file, const YAML::Exception& e) {
  hal::Error err;
  err.file = file;
  err.line = e.mark.line + 1;
  err.reason = e.msg;
  return err;
}

// The top-level keys; parse_config catches yaml-cpp's exceptions around it.
bool parse_root(const YAML::Node& root, const std::string& file, Config& c, hal::Error& error) {
  // A section that must be a mapping, read by parse(node, file, c).
  const auto mapping = [&](const YAML::Node& v, const std::string& k, auto parse) {
    if (v.IsMap()) return passed(parse(v, file, c), error);
    error = at(file, v, k, "expected a mapping");
    return false;
  };
  {
    for (const auto& kv : root) {
      const std::string k = kv.first.as<std::string>();
      const YAML::Node& v = kv.second;
      bool ok = true;
      if (k == "can") ok = get_string(v, file, k, c.can, error);
      else if (k == "rate_hz") ok = read_value(v, file, k, c.rate_hz, error);
      else if (k == "time_scale") ok = read_value(v, file, k, c.time_scale, error);
      else if (k == "rt") ok = read_value(v, file, k, c.rt, error);
      else if (k == "rt_priority") ok = read_value(v, file, k, c.rt_priority, error);
      else if (k == "collect_fraction") ok = read_value(v, file, k, c.collect_fraction, error);
      else if (k == "duration_s") ok = read_value(v, file, k, c.duration_s, error);
      else if (k == "exit_on_arrival") ok = read_value(v, file, k, c.exit_on_arrival, error);
      else if (k == "settle_s") ok = read_value(v, file, k, c.settle_s, error);
      else if (k == "startup_fault_reset") {
        std::string p;
        ok = get_string(v, file, k, p, error);
        if (ok && !hal::parse_startup_fault_reset(p.c_str(), c.startup_fault_reset)) {
          error = at(file, v, k, "expected communication, all or none");
          ok = false;
        }
      } else if (k == "hand") {
        std::string h;
        ok = get_string(v, file, k, h, error);
        if (ok && h == "fine") c.hand = kinematics::HandModel::kFine;
        else if (ok && h == "coarse") c.hand = kinematics::HandModel::kCoarse;
        else if (ok) {
          error = at(file, v, k, "expected fine or coarse");
          ok = false;
        }
      } else if (k == "fingers") {
        std::string f;
        ok = get_string(v, file, k, f, error);
        if (ok && f == "travel") c.fingers = kinematics::Fingers::kTravel;
        else if (ok && f == "closed") c.fingers = kinematics::Fingers::kClosed;
        else if (ok) {
          error = at(file, v, k, "expected travel (bodies over every opening) or closed");
          ok = false;
        }
      } else if (k == "target") {
        if (!v.IsMap()) {
          error = at(file, v, k, "expected a mapping (position, orientation, tolerance)");
          return false;
        }
        ivpf::Target t;
        for (const auto& tk : v) {
          const std::string n = tk.first.as<std::string>();
          std::vector<double> xs;
          if (n == "position") {
            ok = get_vector(tk.second, file, "target.position", 3, xs, error);
            if (ok) t.position = ivpf::Vec3(xs[0], xs[1], xs[2]);
          } else if (n == "orientation") {
            ok = get_vector(tk.second, file, "target.orientation", 4, xs, error);
            if (ok) {
              const hal::Result<> r = set_orientation_target(xs, t);
              if (!r) error = at(file, tk.second, "target.orientation", r.error().reason);
              ok = r.ok();
            }
          } else if (n == "tolerance") {
            ok = read_value(tk.second, file, "target.tolerance", c.tolerance, error);
          } else {
            error = at(file, tk.first, "target." + n, "unknown key");
            ok = false;
          }
          if (!ok) return false;
        }
        if (!v["position"]) {
          error = at(file, v, "target.position", "missing");
          return false;
        }
        c.target = t;
        c.has_target = true;
      } else if (k == "ivpf") {
        ok = mapping(v, k, parse_ivpf);
      } else if (k == "watchdog") {
        ok = mapping(v, k, parse_watchdog);
      } else if (k == "safety") {
        ok = passed(read_safety_parameters(v, file, k, c.safety), error);
      } else if (k == "route") {
        ok = passed(read_route_parameters(v, file, k, c.route), error);
      } else if (k == "envelope") {
        ok = mapping(v, k, parse_envelope);
      } else if (k == "sensor") {
        ok = mapping(v, k, parse_sensor);
      } else if (k == "cell") {
        ok = mapping(v, k, parse_cell);
      } else if (k == "telemetry") {
        if (!v.IsMap()) {
          error = at(file, v, k, "expected a mapping (csv, every)");
          return false;
        }
        for (const auto& tk : v) {
          const std::string n = tk.first.as<std::string>();
          if (n == "csv") ok = get_string(tk.second, file, "telemetry.csv", c.telemetry.csv_path, error);
          else if (n == "every") ok = read_value(tk.second, file, "telemetry.every", c.telemetry.every, error);
          else {
            error = at(file, tk.first, "telemetry." + n, "unknown key");
            ok = false;
          }
          if (!ok) return false;
        }
      } else if (k == "command_socket") {
        if (!v.IsMap()) {
          error = at(file, v, k, "expected a mapping (path, group)");
          return false;
        }
        for (const auto& tk : v) {
          const std::string n = tk.first.as<std::string>();
          if (n == "path") ok = get_string(tk.second, file, "command_socket.path", c.command_socket.path, error);
          else if (n == "group") ok = get_string(tk.second, file, "command_socket.group", c.command_socket.group, error);
          else {
            error = at(file, tk.first, "command_socket." + n, "unknown key");
            ok = false;
          }
          if (!ok) return false;
        }
      } else {
        error = at(file, kv.first, k, "unknown key");
        return false;
      }
      if (!ok) return false;
    }
  }
  return true;
}

}  // namespace

hal::Result<> parse_config(const std::string& yaml_text, const std::string& file, Config& c) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return yaml_error(file, e);
  }
  if (root.IsNull()) return {};
  if (!root.IsMap()) return hal::Error{file, "", "expected a mapping at the top level"};
  hal::Error error;
  try {
    if (!parse_root(root, file, c, error)) return error;
  } catch (const YAML::Exception& e) {
    return yaml_error(file, e);
  }
  return {};
}

hal::Result<> load_config(const std::string& path, Config& out) {
  std::ifstream f(path);
  if (!f) return hal::Error{path, "", "cannot read"};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_config(ss.str(), path, out);
}

}  // namespace firmware::config
