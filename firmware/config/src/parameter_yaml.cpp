// The controller's parameter sections in YAML (see firmware/config/parameter_yaml.hpp): one reader for the
// firmware's configuration and the scenario files, one writer.
#include "firmware/config/parameter_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <sstream>
#include <utility>

#include "hal/config/reader.hpp"

namespace firmware::config {
namespace {

constexpr const char* kSpeedInRadians = "max_joint_speed";      // rad/s, the field itself
constexpr const char* kSpeedInDegrees = "max_joint_speed_deg";  // degrees/s, read into it
constexpr double kDeg = std::numbers::pi / 180.0;

// The bool fields of ivpf::Parameters, written true | false.
struct Flag {
  const char* name;
  bool ivpf::Parameters::*field;
};
constexpr Flag kFlags[] = {{"tangential", &ivpf::Parameters::tangential}, {"vpf", &ivpf::Parameters::vpf}};

// Spellings that were accepted once (the firmware's configuration had its own) and the one that
// replaced each.
struct Retired {
  const char* name;
  const char* value;
  const char* replacement;
};
constexpr Retired kRetired[] = {
    {"orientation", "point", "point_at_target"},
    {"angular_law", "euler", "euler_xyz"},
    {"angular_law", "rotvec", "rotation_vector"},
};

// The on/off switches of the safety and route tables, which also take true | false.
constexpr const char* kSwitches[] = {"enabled", "evade"};

// The error at node `n` of `file` (hal::config's "file:line: field: reason").
hal::Error at(const std::string& file, const YAML::Node& n, const std::string& field, const std::string& reason) {
  return hal::config::Reader(file).error(n, field, reason);
}

// A result's value into `out` (nothing on an error).
template <typename T>
hal::Result<> into(hal::Result<T> r, T& out) {
  if (!r.ok()) return r.error();
  out = std::move(r).value();
  return {};
}

hal::Result<> read_number(const YAML::Node& n, const std::string& file, const std::string& field, double& out) {
  return into(hal::config::Reader(file).number(n, field), out);
}

hal::Result<> read_flag(const YAML::Node& n, const std::string& file, const std::string& field, bool& out) {
  return into(hal::config::Reader(file).boolean(n, field), out);
}

// "expected a, b or c" over a nullptr-terminated list.
std::string expected(const char* const* values) {
  std::string s = "expected";
  for (const char* const* v = values; *v != nullptr; ++v) {
    s += v == values ? " " : v[1] == nullptr ? " or " : ", ";
    s += *v;
  }
  return s;
}

hal::Result<> read_choice(const YAML::Node& n, const std::string& file, const std::string& field, const char* name,
                          const char* const* values, ivpf::Parameters& p) {
  const std::string v = n.IsScalar() ? n.Scalar() : std::string();
  if (n.IsScalar() && ivpf::set_choice_parameter(p, name, v.c_str())) return {};
  if (const char* now = replacement_spelling(name, v.c_str())) {
    return at(file, n, field, "'" + v + "' is no longer accepted; write '" + now + "'");
  }
  return at(file, n, field, expected(values));
}

bool is_numeric(const std::string& key) {
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    if (key == *n) return true;
  }
  return false;
}

hal::Result<> read_entry(const YAML::Node& key_node, const YAML::Node& v, const std::string& file,
                         const std::string& field, const std::string& key, ivpf::Parameters& p) {
  if (const char* const* values = ivpf::choice_parameter_values(key.c_str())) {
    return read_choice(v, file, field, key.c_str(), values, p);
  }
  for (const Flag& f : kFlags) {
    if (key == f.name) return read_flag(v, file, field, p.*f.field);
  }
  const bool degrees = key == kSpeedInDegrees;
  if (!degrees && !is_numeric(key)) return at(file, key_node, field, "unknown controller parameter");
  double x = 0.0;
  if (hal::Result<> r = read_number(v, file, field, x); !r.ok()) return r;
  if (degrees) {
    p.max_joint_speed = x * kDeg;
  } else {
    ivpf::set_parameter(p, key.c_str(), x);
  }
  return {};
}

// "section.key", the field an error names.
std::string field_of(const std::string& section, const std::string& key) {
  std::string f = section;
  f += '.';
  f += key;
  return f;
}

// A section of one of ivpf's numeric tables: `set` is that table.
template <typename P>
hal::Result<> read_table(const YAML::Node& map, const std::string& file, const std::string& section, const char* what,
                         bool (*set)(P&, const char*, double) noexcept, P& params) {
  if (!map.IsMap()) return at(file, map, section, std::string("expected a mapping of ") + what + " parameter names to values");
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    const std::string field = field_of(section, key);
    P probe = params;
    if (!set(probe, key.c_str(), 0.0)) return at(file, kv.first, field, std::string("unknown ") + what + " parameter");
    bool is_switch = false;
    for (const char* s : kSwitches) is_switch = is_switch || key == s;
    double x = 0.0;
    bool on = false;
    if (is_switch && kv.second.IsScalar() && YAML::convert<bool>::decode(kv.second, on)) {
      x = on ? 1.0 : 0.0;
    } else if (hal::Result<> r = read_number(kv.second, file, field, x); !r.ok()) {
      return r;
    }
    if (!set(params, key.c_str(), x)) return at(file, kv.second, field, "not a valid value");
  }
  return {};
}

}  // namespace

hal::Result<> read_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                              ivpf::Parameters& p, const char* skip) {
  if (!map.IsMap()) return at(file, map, section, "expected a mapping of parameter names to values");
  if (map[kSpeedInRadians] && map[kSpeedInDegrees]) {
    return at(file, map[kSpeedInDegrees], field_of(section, kSpeedInDegrees),
              "give either max_joint_speed (rad/s) or max_joint_speed_deg, not both");
  }
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (skip != nullptr && key == skip) continue;
    if (hal::Result<> r = read_entry(kv.first, kv.second, file, field_of(section, key), key, p); !r.ok()) return r;
  }
  return {};
}

hal::Result<> read_safety_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                                     ivpf::safety::SafetyParameters& p) {
  return read_table(map, file, section, "safety-layer", &ivpf::safety::set_safety_parameter, p);
}

hal::Result<> read_route_parameters(const YAML::Node& map, const std::string& file, const std::string& section,
                                    ivpf::route::RouteParameters& p) {
  return read_table(map, file, section, "route", &ivpf::route::set_route_parameter, p);
}

const char* replacement_spelling(const char* name, const char* value) noexcept {
  if (name == nullptr || value == nullptr) return nullptr;
  for (const Retired& r : kRetired) {
    if (std::strcmp(name, r.name) == 0 && std::strcmp(value, r.value) == 0) return r.replacement;
  }
  return nullptr;
}

bool set_ivpf_parameter(ivpf::Parameters& p, const std::string& name, double value) noexcept {
  if (ivpf::set_parameter(p, name.c_str(), value)) return true;
  for (const Flag& f : kFlags) {
    if (name == f.name) {
      p.*f.field = value != 0.0;
      return true;
    }
  }
  const char* const* values = ivpf::choice_parameter_values(name.c_str());
  if (values == nullptr) return false;
  int count = 0;
  while (values[count] != nullptr) ++count;
  if (!(value >= 0.0 && value < count && value == std::floor(value))) return false;
  return ivpf::set_choice_parameter(p, name.c_str(), values[static_cast<int>(value)]);
}

std::string ivpf_parameters_yaml(const ivpf::Parameters& p, const std::string& indent) {
  std::ostringstream o;
  char buf[64];
  for (const char* const* name = ivpf::parameter_names(); *name != nullptr; ++name) {
    double v = 0.0;
    ivpf::get_parameter(p, *name, v);
    std::snprintf(buf, sizeof buf, "%.17g", v);
    o << indent << *name << ": " << buf << "\n";
  }
  for (const Flag& f : kFlags) {
    o << indent << f.name << ": " << (p.*f.field ? "true" : "false") << "\n";
  }
  for (const char* const* name = ivpf::choice_parameter_names(); *name != nullptr; ++name) {
    o << indent << *name << ": " << ivpf::get_choice_parameter(p, *name) << "\n";
  }
  return o.str();
}

}  // namespace firmware::config
