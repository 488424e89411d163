// RunResult <-> JSON (see sim/report/result_json.hpp).
#include "sim/report/result_json.hpp"

#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

namespace sim::report {
namespace {

using nlohmann::json;

json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// The fields of LayerCounts by their JSON names, in the order they are read back.
using LayerField = std::variant<int LayerCounts::*, long long LayerCounts::*, double LayerCounts::*,
                                std::string LayerCounts::*>;
const std::pair<const char*, LayerField> kLayerFields[] = {
    {"cycles", &LayerCounts::cycles},
    {"limits", &LayerCounts::limits},
    {"safety_active", &LayerCounts::safety_active},
    {"safety_evade", &LayerCounts::safety_evade},
    {"safety_stop", &LayerCounts::safety_stop},
    {"monitor_limited", &LayerCounts::monitor_limited},
    {"min_monitor_scale", &LayerCounts::min_monitor_scale},
    {"faults", &LayerCounts::faults},
    {"first_fault", &LayerCounts::first_fault},
    {"route_plans", &LayerCounts::route_plans},
    {"routes_found", &LayerCounts::routes_found},
    {"routes_abandoned", &LayerCounts::routes_abandoned},
    {"route_cycles", &LayerCounts::route_cycles},
    {"route_samples", &LayerCounts::route_samples},
    {"route_failure", &LayerCounts::route_failure},
};

json layer_counts_json(const LayerCounts& c) {
  json out = json::object();
  for (const auto& [key, field] : kLayerFields) {
    std::visit(
        [&](auto member) {
          if constexpr (std::is_same_v<decltype(member), double LayerCounts::*>) {
            out[key] = number(c.*member);
          } else {
            out[key] = c.*member;
          }
        },
        field);
  }
  return out;
}

json contact_json(const Contact& c) {
  return json{{"t", number(c.t)},
              {"obstacle", c.obstacle},
              {"link", c.link},
              {"static", c.obstacle_static},
              {"approach_speed_m_s", number(c.approach_speed_m_s)},
              {"depth_m", number(c.depth_m)}};
}

// Reads the fields of one JSON object, remembering the first problem (the field's path, what is
// wrong with it).
class Fields {
 public:
  Fields(const json& j, std::string path, hal::Error& error) : j_(j), path_(std::move(path)), error_(error) {
    if (!j_.is_object()) {
      fail(path_.empty() ? "result" : path_, "expected an object");
    }
  }

  [[nodiscard]] bool ok() const { return error_.reason.empty(); }

  const json* field(const char* key) {
    if (!ok()) {
      return nullptr;
    }
    const auto it = j_.find(key);
    if (it == j_.end()) {
      fail(name(key), "missing");
      return nullptr;
    }
    return &*it;
  }

  // null -> `if_null`.
  double number(const char* key, double if_null) {
    const json* v = field(key);
    if (v == nullptr) return 0.0;
    if (v->is_null()) return if_null;
    if (!v->is_number()) {
      fail(name(key), "expected a number or null");
      return 0.0;
    }
    return v->get<double>();
  }

  int integer(const char* key) {
    const json* v = field(key);
    if (v == nullptr) return 0;
    if (!v->is_number_integer()) {
      fail(name(key), "expected an integer");
      return 0;
    }
    const auto i = v->get<long long>();
    if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) {
      fail(name(key), "out of range");
      return 0;
    }
    return static_cast<int>(i);
  }

  bool boolean(const char* key) {
    const json* v = field(key);
    if (v == nullptr) return false;
    if (!v->is_boolean()) {
      fail(name(key), "expected true or false");
      return false;
    }
    return v->get<bool>();
  }

  // null -> "".
  std::string text(const char* key) {
    const json* v = field(key);
    if (v == nullptr || v->is_null()) return "";
    if (!v->is_string()) {
      fail(name(key), "expected a string");
      return "";
    }
    return v->get<std::string>();
  }

  void fail(const std::string& where, const std::string& what) {
    if (ok()) {
      error_.field = where;
      error_.reason = what;
    }
  }

  [[nodiscard]] std::string name(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const json& j_;
  std::string path_;
  hal::Error& error_;
};

}  // namespace

nlohmann::json to_json(const RunResult& r) {
  const Metrics& m = r.metrics;
  json contacts = json::array();
  for (const Contact& c : m.contacts) {
    contacts.push_back(contact_json(c));
  }
  json out = json{{"scenario", r.scenario},
              {"planner", to_string(r.planner)},
              {"arrived", m.arrived},
              {"collision", m.collision},
              {"time_s", m.arrived ? number(m.time_s) : json(nullptr)},
              {"min_d1_m", number(m.min_d1_m)},
              {"min_d2_m", number(m.min_d2_m)},
              {"final_d0_m", number(m.final_d0_m)},
              {"path_length_m", number(m.path_length_m)},
              {"collision_time_s", m.collision ? number(m.collision_time_s) : json(nullptr)},
              {"collision_with", m.collision ? json(m.collision_with) : json(nullptr)},
              {"min_distance_m", number(m.min_distance_m)},
              {"peak_joint_speed_rad_s", number(m.peak_joint_speed)},
              {"jerk_cost", number(m.jerk_cost)},
              {"planning_time_s", number(m.planning_time_s)},
              {"planning_failed", m.planning_failed},
              {"note", m.note},
              {"contacts", contacts},
              {"contacts_static", m.contacts_static},
              {"contacts_self", m.contacts_self},
              {"min_self_distance_m", number(m.min_self_distance_m)},
              {"contacts_approaching", m.contacts_approaching},
              {"contacts_stopped", m.contacts_stopped},
              {"layers", to_string(m.layers)},
              {"layer_counts", layer_counts_json(m.layer_counts)}};
  // A task's goals (only then: a single target's result is as before).
  if (!m.legs.empty()) {
    json legs = json::array();
    for (const LegMetrics& l : m.legs) {
      legs.push_back(json{{"arrived", l.arrived},
                          {"start_s", l.start_s >= 0.0 ? number(l.start_s) : json(nullptr)},
                          {"time_s", l.arrived ? number(l.time_s) : json(nullptr)},
                          {"min_distance_m", number(l.min_distance_m)},
                          {"contacts", l.contacts}});
    }
    out["legs"] = legs;
  }
  return out;
}

hal::Result<> from_json(const nlohmann::json& j, RunResult& out) {
  hal::Error error;
  RunResult r;
  Metrics& m = r.metrics;
  Fields f(j, "", error);
  r.scenario = f.text("scenario");
  const std::string planner = f.text("planner");
  if (f.ok() && !parse_planner(planner, r.planner)) {
    f.fail("planner", "unknown planner '" + planner + "'");
  }
  m.arrived = f.boolean("arrived");
  m.collision = f.boolean("collision");
  m.planning_failed = f.boolean("planning_failed");
  // A distance is null when there was no such obstacle (+inf) or when nothing ran (NaN).
  const double no_distance =
      m.planning_failed ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
  m.time_s = f.number("time_s", -1.0);
  m.min_d1_m = f.number("min_d1_m", no_distance);
  m.min_d2_m = f.number("min_d2_m", no_distance);
  m.final_d0_m = f.number("final_d0_m", std::numeric_limits<double>::quiet_NaN());
  m.path_length_m = f.number("path_length_m", std::numeric_limits<double>::quiet_NaN());
  m.collision_time_s = f.number("collision_time_s", -1.0);
  m.collision_with = f.text("collision_with");
  m.min_distance_m = f.number("min_distance_m", no_distance);
  m.peak_joint_speed = f.number("peak_joint_speed_rad_s", std::numeric_limits<double>::quiet_NaN());
  m.jerk_cost = f.number("jerk_cost", std::numeric_limits<double>::quiet_NaN());
  m.planning_time_s = f.number("planning_time_s", std::numeric_limits<double>::quiet_NaN());
  m.note = f.text("note");
  m.contacts_static = f.integer("contacts_static");
  m.contacts_self = f.integer("contacts_self");
  m.min_self_distance_m = f.number("min_self_distance_m", no_distance);
  m.contacts_approaching = f.integer("contacts_approaching");
  m.contacts_stopped = f.integer("contacts_stopped");
  const std::string layers = f.text("layers");
  if (f.ok() && !parse_layers(layers, m.layers)) {
    f.fail("layers", "unknown layers '" + layers + "'");
  }
  if (const json* lc = f.field("layer_counts")) {
    Fields g(*lc, "layer_counts", error);
    LayerCounts& c = m.layer_counts;
    for (const auto& [key, field] : kLayerFields) {
      std::visit(
          [&](auto member) {
            using Member = decltype(member);
            if constexpr (std::is_same_v<Member, int LayerCounts::*> ||
                          std::is_same_v<Member, long long LayerCounts::*>) {
              c.*member = g.integer(key);
            } else if constexpr (std::is_same_v<Member, double LayerCounts::*>) {
              c.*member = g.number(key, std::numeric_limits<double>::quiet_NaN());
            } else {
              c.*member = g.text(key);
            }
          },
          field);
    }
  }
  if (const json* ls = j.is_object() && j.contains("legs") ? f.field("legs") : nullptr) {
    if (!ls->is_array()) {
      f.fail("legs", "expected a list");
    } else {
      for (std::size_t i = 0; i < ls->size() && f.ok(); ++i) {
        Fields g((*ls)[i], "legs[" + std::to_string(i) + "]", error);
        LegMetrics l;
        l.arrived = g.boolean("arrived");
        l.start_s = g.number("start_s", -1.0);
        l.time_s = g.number("time_s", -1.0);
        l.min_distance_m = g.number("min_distance_m", std::numeric_limits<double>::infinity());
        l.contacts = g.integer("contacts");
        m.legs.push_back(l);
      }
    }
  }
  if (const json* cs = f.field("contacts")) {
    if (!cs->is_array()) {
      f.fail("contacts", "expected a list");
    } else {
      for (std::size_t i = 0; i < cs->size() && f.ok(); ++i) {
        Fields g((*cs)[i], "contacts[" + std::to_string(i) + "]", error);
        Contact c;
        c.t = g.number("t", std::numeric_limits<double>::quiet_NaN());
        c.obstacle = g.text("obstacle");
        c.link = g.integer("link");
        c.obstacle_static = g.boolean("static");
        c.approach_speed_m_s = g.number("approach_speed_m_s", std::numeric_limits<double>::quiet_NaN());
        c.depth_m = g.number("depth_m", std::numeric_limits<double>::quiet_NaN());
        m.contacts.push_back(c);
      }
    }
  }
  if (!f.ok()) {
    return error;
  }
  out = std::move(r);
  return {};
}

std::string metrics_json(const RunResult& r) {
  return to_json(r).dump();
}

}  // namespace sim::report
